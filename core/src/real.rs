//! The scalar types generated code is emitted for: `f64` (the default), `f32` (embedded
//! controllers with a single-precision FPU) and [`Lanes`](crate::Lanes) (several states per
//! call). Generated code reaches the trigonometry through this trait (and, in batches, the
//! points where a value passes through memory, and the fused multiply-add), so one emitted
//! body serves each of them; the rest of the arithmetic is the types' own operators.

use crate::trig;
use core::ops::{Add, Mul};

/// Sine and cosine for a scalar type of generated code, `through_memory`, and the fused
/// multiply-add of [`Fused`](crate::dispatch::Fused) copies.
pub trait Real: Copy + Add<Output = Self> + Mul<Output = Self> {
    /// The type of the robot's constants in this type's code: `f32` for `f32`, else `f64`.
    type Constant: Copy;

    /// A constant as a value of this type (every lane of a batch).
    fn splat(k: Self::Constant) -> Self;

    /// `self * b + c` rounded once. With `std` a fused multiply-add: one instruction where
    /// the code is compiled with the FMA feature (the AVX2 and AVX-512 copies,
    /// `dh_core::dispatch`). Without `std` (no `mul_add` in `core`), `self * b + c`.
    fn fused_mul_add(self, b: Self, c: Self) -> Self;

    /// (sin x, cos x).
    fn sin_cos(self) -> (Self, Self);

    /// The sines and cosines of all of a robot's joint angles in one call, so that a type
    /// can evaluate them together (for `f64`, the branch-free SIMD kernel of [`trig`]; for
    /// [`Lanes`](crate::Lanes), the same kernel over all joints' lanes at once).
    #[inline(always)]
    fn sin_cos_array<const N: usize>(x: [Self; N]) -> ([Self; N], [Self; N]) {
        let (mut sines, mut cosines) = (x, x);
        for j in 0..N {
            (sines[j], cosines[j]) = x[j].sin_cos();
        }
        (sines, cosines)
    }

    /// `self`. Batch code passes a value through here where it lets it go through memory:
    /// for [`Lanes`](crate::Lanes) a store and a load, where the compiler's SLP vectoriser
    /// starts and ends its trees (see `dh-codegen`'s `vector_trees`). No other type has a
    /// reason to.
    #[inline(always)]
    fn through_memory(self) -> Self {
        self
    }

    /// tanh x: the smooth sign of the drives' Coulomb friction. `libm`'s for every type, so
    /// that `f64` and each lane give the same bits, with `std` or without.
    fn tanh(self) -> Self;

    #[inline(always)]
    fn sin(self) -> Self {
        self.sin_cos().0
    }

    #[inline(always)]
    fn cos(self) -> Self {
        self.sin_cos().1
    }
}

/// All through the branch-free kernel, lone angles too, so that `f64` and every lane of
/// [`Lanes`](crate::Lanes) give the same bits, with `std` or without.
impl Real for f64 {
    type Constant = f64;
    #[inline(always)]
    fn splat(k: f64) -> f64 {
        k
    }
    #[inline(always)]
    fn fused_mul_add(self, b: f64, c: f64) -> f64 {
        #[cfg(feature = "std")]
        return std::primitive::f64::mul_add(self, b, c);
        #[cfg(not(feature = "std"))]
        return self * b + c;
    }
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        let (s, c) = trig::sin_cos_array([self]);
        (s[0], c[0])
    }
    #[inline(always)]
    fn sin_cos_array<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
        trig::sin_cos_array(x)
    }
    #[inline(always)]
    fn tanh(self) -> f64 {
        libm::tanh(self)
    }
}

impl Real for f32 {
    type Constant = f32;
    #[inline(always)]
    fn splat(k: f32) -> f32 {
        k
    }
    #[inline(always)]
    fn fused_mul_add(self, b: f32, c: f32) -> f32 {
        #[cfg(feature = "std")]
        return std::primitive::f32::mul_add(self, b, c);
        #[cfg(not(feature = "std"))]
        return self * b + c;
    }
    #[inline(always)]
    fn sin_cos(self) -> (f32, f32) {
        libm::sincosf(self)
    }
    #[inline(always)]
    fn sin(self) -> f32 {
        libm::sinf(self)
    }
    #[inline(always)]
    fn cos(self) -> f32 {
        libm::cosf(self)
    }
    #[inline(always)]
    fn tanh(self) -> f32 {
        libm::tanhf(self)
    }
}
