//! [`Lanes`]: `L` values of `f64` that move together, one lane per robot state, with the
//! arithmetic operators lane by lane. Generated batch functions evaluate the same straight-line
//! code on `Lanes<4>` or `Lanes<8>`, and the compiler turns each operation into SIMD
//! instructions across the states; every lane's result is bit for bit the scalar one.

use crate::real::Real;
use crate::trig;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// `L` states' values of one quantity, lane `k` belonging to state `k`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct Lanes<const L: usize>(pub [f64; L]);

impl<const L: usize> Lanes<L> {
    /// Every lane set to `value`.
    #[inline(always)]
    pub const fn splat(value: f64) -> Self {
        Lanes([value; L])
    }

    /// `L` states of `N` joints, lane by lane: `gather(&states)[j].0[k]` is `states[k][j]`.
    #[inline]
    pub fn gather<const N: usize>(states: &[[f64; N]; L]) -> [Self; N] {
        core::array::from_fn(|j| Lanes(core::array::from_fn(|k| states[k][j])))
    }

    /// The inverse of [`gather`](Self::gather): state `k`'s `N` values.
    #[inline]
    pub fn scatter<const N: usize>(values: &[Self; N]) -> [[f64; N]; L] {
        core::array::from_fn(|k| core::array::from_fn(|j| values[j].0[k]))
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Lanes(trig::map(|k| f(self.0[k])))
    }

    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Lanes(trig::map(|k| f(self.0[k], other.0[k])))
    }
}

impl<const L: usize> From<f64> for Lanes<L> {
    #[inline(always)]
    fn from(value: f64) -> Self {
        Self::splat(value)
    }
}

impl<const L: usize> Default for Lanes<L> {
    fn default() -> Self {
        Self::splat(0.0)
    }
}

/// `Lanes op Lanes`, `Lanes op f64` and `f64 op Lanes`: generated code mixes the states'
/// values with the robot's constants.
macro_rules! lane_operator {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const L: usize> $trait for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                self.zip(other, |a, b| a $op b)
            }
        }
        impl<const L: usize> $trait<f64> for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: f64) -> Self {
                self.map(|a| a $op other)
            }
        }
        impl<const L: usize> $trait<Lanes<L>> for f64 {
            type Output = Lanes<L>;
            #[inline(always)]
            fn $method(self, other: Lanes<L>) -> Lanes<L> {
                other.map(|b| self $op b)
            }
        }
    };
}

lane_operator!(Add, add, +);
lane_operator!(Sub, sub, -);
lane_operator!(Mul, mul, *);
lane_operator!(Div, div, /);

impl<const L: usize> AddAssign for Lanes<L> {
    #[inline(always)]
    fn add_assign(&mut self, other: Self) {
        *self = *self + other;
    }
}

impl<const L: usize> SubAssign for Lanes<L> {
    #[inline(always)]
    fn sub_assign(&mut self, other: Self) {
        *self = *self - other;
    }
}

impl<const L: usize> MulAssign for Lanes<L> {
    #[inline(always)]
    fn mul_assign(&mut self, other: Self) {
        *self = *self * other;
    }
}

/// For code generic over `num_traits` numbers (the runtime recursion's scalar).
impl<const L: usize> num_traits::Zero for Lanes<L> {
    #[inline(always)]
    fn zero() -> Self {
        Self::splat(0.0)
    }
    fn is_zero(&self) -> bool {
        self.0.iter().all(|v| *v == 0.0)
    }
}

impl<const L: usize> num_traits::One for Lanes<L> {
    #[inline(always)]
    fn one() -> Self {
        Self::splat(1.0)
    }
}

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|a| -a)
    }
}

/// A value on a cache line of its own, where [`Real::through_memory`] stores it: a 512-bit
/// store and load that straddled two lines would cost a split access each and could not
/// forward, and where an 8-byte aligned slot falls depends on the caller's stack.
#[repr(align(64))]
struct CacheLine<T>(T);

impl<const L: usize> Real for Lanes<L> {
    type Constant = f64;
    #[inline(always)]
    fn splat(k: f64) -> Self {
        Lanes::splat(k)
    }
    /// Lane by lane, as `f64`'s (a plain loop, which the compiler vectorises).
    #[inline(always)]
    fn fused_mul_add(self, b: Self, c: Self) -> Self {
        let mut out = c;
        for k in 0..L {
            out.0[k] = self.0[k].fused_mul_add(b.0[k], c.0[k]);
        }
        out
    }
    /// Lane by lane, as `f64`'s.
    #[inline(always)]
    fn tanh(self) -> Self {
        let mut out = self;
        for v in &mut out.0 {
            *v = libm::tanh(*v);
        }
        out
    }
    /// The branch-free kernel across the lanes, or `libm` lane by lane for a lane beyond
    /// [`trig::REDUCTION_LIMIT`]: the same values as `f64`'s.
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = trig::sin_cos_array(self.0);
        (Lanes(s), Lanes(c))
    }
    /// All joints' lanes through the kernel together, with one range test for all of them; one
    /// lane beyond [`trig::REDUCTION_LIMIT`] (or NaN) sends every angle through the fallback,
    /// each still with `f64`'s bits.
    #[inline(always)]
    fn sin_cos_array<const N: usize>(x: [Self; N]) -> ([Self; N], [Self; N]) {
        // Plain loops: `array::map` can stay a call, compiled without the caller's features.
        let mut angles = [[0.0; L]; N];
        for (a, v) in angles.iter_mut().zip(x) {
            *a = v.0;
        }
        let (s, c) = trig::sin_cos_array(angles);
        let (mut sines, mut cosines) = (x, x);
        for j in 0..N {
            (sines[j], cosines[j]) = (Lanes(s[j]), Lanes(c[j]));
        }
        (sines, cosines)
    }
    /// A `black_box` of the value in a cache-line aligned slot (`CacheLine`): in practice
    /// (rustc today) the value is stored and loaded again; its bits are unchanged whatever the
    /// compiler does.
    #[inline(always)]
    fn through_memory(self) -> Self {
        core::hint::black_box(CacheLine(self)).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operators_and_transposition_act_lane_by_lane() {
        let a = Lanes([1.0, -2.0, 3.5, 0.25]);
        let b = Lanes([4.0, 0.5, -1.0, 8.0]);
        assert_eq!((a + b).0, [5.0, -1.5, 2.5, 8.25]);
        assert_eq!((a - 1.0).0, [0.0, -3.0, 2.5, -0.75]);
        assert_eq!((2.0 * a).0, [2.0, -4.0, 7.0, 0.5]);
        assert_eq!((1.0 / b).0, [0.25, 2.0, -1.0, 0.125]);
        assert_eq!((-(a * b)).0, [-4.0, 1.0, 3.5, -2.0]);
        let states = [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0], [7.0, 8.0]];
        let lanes = Lanes::gather(&states);
        assert_eq!(lanes[1].0, [2.0, 4.0, 6.0, 8.0]);
        assert_eq!(Lanes::scatter(&lanes), states);
        let (s, c) = Lanes([0.5, 1.0e6, -3.0, 2.0]).sin_cos();
        for (k, x) in [0.5f64, 1.0e6, -3.0, 2.0].into_iter().enumerate() {
            let (ls, lc) = libm::sincos(x);
            assert!(
                (s.0[k] - ls).abs() <= 2.0 * f64::EPSILON
                    && (c.0[k] - lc).abs() <= 2.0 * f64::EPSILON
            );
        }
    }

    #[test]
    fn sin_cos_array_gives_each_lane_f64s_bits() {
        // 2.0 keeps every angle in the kernel; 1e6 and NaN in one lane send all of them through
        // the fallback. Each angle must get the bits `f64` gives it alone.
        for far in [2.0, 1.0e6, f64::NAN] {
            let x = [
                Lanes([0.5, far, -3.0, 7.0]),
                Lanes([1.0e4, -0.0, 2.5, -9.75]),
            ];
            let (s, c) = Lanes::sin_cos_array(x);
            for j in 0..2 {
                for k in 0..4 {
                    let (fs, fc) = Real::sin_cos(x[j].0[k]);
                    assert_eq!(
                        s[j].0[k].to_bits(),
                        fs.to_bits(),
                        "sin of joint {j} lane {k}"
                    );
                    assert_eq!(
                        c[j].0[k].to_bits(),
                        fc.to_bits(),
                        "cos of joint {j} lane {k}"
                    );
                }
            }
        }
    }
}
