//! Sine and cosine of many angles at once, without branches, so that the compiler can put
//! several angles in one SIMD register: one Cody-Waite range reduction and one pair of
//! polynomials per angle, the quadrant applied by bit selection instead of a branch.
//!
//! The reduction subtracts n * pi/2 in three parts of 33 bits and a tail (each product of the
//! first two exact while |n| < 2^20, the second subtraction's error recovered exactly), the
//! kernels are the classic fdlibm minimax polynomials on [-pi/4, pi/4], evaluated in Estrin's
//! form for a shorter chain of dependent operations, with the reduction's tail as a
//! correction term. Within [`REDUCTION_LIMIT`] the results are
//! within 1 ulp of `libm`'s sine and cosine (measured in the tests and by
//! `examples/variant_accuracy.rs`); beyond it, and for non-finite angles, those angles fall back
//! to `libm`'s scalar functions.

/// Largest |angle| (rad) the branch-free reduction handles; beyond it [`sin_cos_array`]
/// falls back to the scalar functions. Well inside the three-part reduction's exact range.
pub const REDUCTION_LIMIT: f64 = 1.0e5;

const FRAC_2_PI: f64 = core::f64::consts::FRAC_2_PI;
// pi/2 = PIO2_1 + PIO2_2 + PIO2_3 + PIO2_3T: three leading parts of 33 bits and a tail.
const PIO2_1: f64 = 1.5707963267341256;
const PIO2_2: f64 = 6.077100506303966e-11;
const PIO2_3: f64 = 2.0222662487111665e-21;
const PIO2_3T: f64 = 8.4784276603689e-32;
/// 1.5 * 2^52: adding it rounds to an integer and leaves that integer in the low bits.
const ROUNDING: f64 = 6_755_399_441_055_744.0;

// Minimax coefficients on [-pi/4, pi/4] (fdlibm's k_sin.c, k_cos.c).
const S1: f64 = -0.16666666666666632;
const S2: f64 = 0.00833333333332249;
const S3: f64 = -0.0001984126982985795;
const S4: f64 = 2.7557313707070068e-06;
const S5: f64 = -2.5050760253406863e-08;
const S6: f64 = 1.58969099521155e-10;
const C1: f64 = 0.0416666666666666;
const C2: f64 = -0.001388888888887411;
const C3: f64 = 2.480158728947673e-05;
const C4: f64 = -2.7557314351390663e-07;
const C5: f64 = 2.087572321298175e-09;
const C6: f64 = -1.1359647557788195e-11;

/// (sin x, cos x) for |x| <= [`REDUCTION_LIMIT`], branch-free. Other inputs give garbage,
/// which [`sin_cos_array`] never returns.
#[inline(always)]
pub fn sin_cos_reduced(x: f64) -> (f64, f64) {
    let (s, c) = sin_cos_lanes([x]);
    (s[0], c[0])
}

/// `[f(0), .., f(L - 1)]` by a plain loop, which inlines and vectorises where
/// `core::array::from_fn` is sometimes left as a call (compiled without the caller's target
/// features).
#[inline(always)]
pub(crate) fn map<const L: usize>(f: impl Fn(usize) -> f64) -> [f64; L] {
    let mut out = [0.0; L];
    for (i, v) in out.iter_mut().enumerate() {
        *v = f(i);
    }
    out
}

/// Angles the kernel evaluates together: a plain array (a robot's joints, or a batch's lanes)
/// or a batch's joints by lanes, which is one array of all of them in memory. Sealed: the
/// kernel indexes every step's array by the positions of [`Angles::angles`], so only these
/// two layouts, whose three methods agree on length and order, implement it.
pub trait Angles: Copy + sealed::Sealed {
    /// The angles in order (a batch's joint by joint, lane by lane within a joint).
    fn angles(&self) -> &[f64];
    /// The same angles, to write, in the same order.
    fn angles_mut(&mut self) -> &mut [f64];
    /// The array whose angle `i` is `f(i)`, in the order of [`Angles::angles`].
    fn from_fn(f: impl Fn(usize) -> f64) -> Self;
}

mod sealed {
    pub trait Sealed {}
    impl<const L: usize> Sealed for [f64; L] {}
    impl<const L: usize, const N: usize> Sealed for [[f64; L]; N] {}
}

impl<const L: usize> Angles for [f64; L] {
    #[inline(always)]
    fn angles(&self) -> &[f64] {
        self
    }
    #[inline(always)]
    fn angles_mut(&mut self) -> &mut [f64] {
        self
    }
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> f64) -> Self {
        map(f)
    }
}

impl<const L: usize, const N: usize> Angles for [[f64; L]; N] {
    #[inline(always)]
    fn angles(&self) -> &[f64] {
        self.as_flattened()
    }
    #[inline(always)]
    fn angles_mut(&mut self) -> &mut [f64] {
        self.as_flattened_mut()
    }
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> f64) -> Self {
        let mut out = [[0.0; L]; N];
        for (i, v) in out.angles_mut().iter_mut().enumerate() {
            *v = f(i);
        }
        out
    }
}

/// [`sin_cos_reduced`] over all angles of `x`, written step by step over the whole array so
/// that each step becomes SIMD instructions.
#[inline(always)]
pub fn sin_cos_lanes<A: Angles>(x: A) -> (A, A) {
    let x = x.angles();
    let shifted = A::from_fn(|i| x[i] * FRAC_2_PI + ROUNDING);
    let shifted = shifted.angles();
    let n = A::from_fn(|i| shifted[i] - ROUNDING);
    let n = n.angles();
    // x - n pi/2 as r + tail. x - n PIO2_1 and n PIO2_2 are exact; the second subtraction's
    // rounding error is recovered exactly (Fast2Sum: |hi| >= |n PIO2_2|), so the chain of
    // dependent steps is short, and the last two parts only enter the tail.
    let hi = A::from_fn(|i| x[i] - n[i] * PIO2_1);
    let hi = hi.angles();
    let w2 = A::from_fn(|i| n[i] * PIO2_2);
    let w2 = w2.angles();
    let r2 = A::from_fn(|i| hi[i] - w2[i]);
    let r2 = r2.angles();
    let rest = A::from_fn(|i| n[i] * PIO2_3 + n[i] * PIO2_3T);
    let rest = rest.angles();
    let low = A::from_fn(|i| ((hi[i] - r2[i]) - w2[i]) - rest[i]);
    let low = low.angles();
    let r = A::from_fn(|i| r2[i] + low[i]);
    let r = r.angles();
    let tail = A::from_fn(|i| (r2[i] - r[i]) + low[i]);
    let tail = tail.angles();

    // The polynomials in Estrin's form (pairs, then powers of z) rather than Horner's: fewer
    // dependent steps.
    let z = A::from_fn(|i| r[i] * r[i]);
    let z = z.angles();
    let sine = A::from_fn(|i| {
        let (z, z2) = (z[i], z[i] * z[i]);
        let v = z * r[i];
        let p = (S2 + z * S3) + z2 * ((S4 + z * S5) + z2 * S6);
        r[i] - ((z * (0.5 * tail[i] - v * p) - tail[i]) - v * S1)
    });
    let sine = sine.angles();
    let cosine = A::from_fn(|i| {
        let z = z[i];
        let (w, w2) = (z * z, z * z * (z * z));
        // z q = C1 z^2 + .. + C6 z^7 as w (C1 + C2 z) + w^2 (C3 + C4 z) + w^3 (C5 + C6 z).
        let zq = (w * (C1 + z * C2) + w2 * (C3 + z * C4)) + w2 * w * (C5 + z * C6);
        let half = 0.5 * z;
        let one_minus = 1.0 - half;
        one_minus + (((1.0 - one_minus) - half) + (zq - r[i] * tail[i]))
    });
    let cosine = cosine.angles();

    // Quadrant k: sin x = (s, c, -s, -c)[k], cos x = (c, -s, -c, s)[k].
    let select = |i: usize, sine_first: bool| {
        let quadrant = shifted[i].to_bits();
        let swap = 0u64.wrapping_sub(quadrant & 1);
        let (sb, cb) = (sine[i].to_bits(), cosine[i].to_bits());
        if sine_first {
            f64::from_bits(((sb & !swap) | (cb & swap)) ^ ((quadrant & 2) << 62))
        } else {
            let sign = (quadrant.wrapping_add(1) & 2) << 62;
            f64::from_bits(((cb & !swap) | (sb & swap)) ^ sign)
        }
    };
    (
        A::from_fn(|i| select(i, true)),
        A::from_fn(|i| select(i, false)),
    )
}

/// The sines and cosines of all angles of `x`: the branch-free kernel over all of them at once
/// when every angle is within [`REDUCTION_LIMIT`] (the usual case, one test for the whole
/// array); otherwise angle by angle, `libm`'s scalar functions for those beyond it. Either way
/// an angle gets the same bits whatever its neighbours.
#[inline(always)]
pub fn sin_cos_array<A: Angles>(x: A) -> (A, A) {
    let in_range = x
        .angles()
        .iter()
        .fold(true, |all, v| all & (v.abs() <= REDUCTION_LIMIT));
    if in_range {
        sin_cos_lanes(x)
    } else {
        let (mut sines, mut cosines) = (x, x);
        let outputs = sines.angles_mut().iter_mut().zip(cosines.angles_mut());
        for ((s, c), v) in outputs.zip(x.angles()) {
            (*s, *c) = match v.abs() <= REDUCTION_LIMIT {
                true => sin_cos_reduced(*v),
                false => libm::sincos(*v),
            };
        }
        (sines, cosines)
    }
}

/// The distance of two finite values in units in the last place (the number of doubles
/// between them; +0 and -0 are the same), for accuracy measurements.
pub fn ulp_distance(a: f64, b: f64) -> u64 {
    let key = |v: f64| {
        let bits = v.to_bits() as i64;
        if bits < 0 {
            i64::MIN - bits
        } else {
            bits
        }
    };
    key(a).abs_diff(key(b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ulp_distance as ulps;

    #[test]
    fn within_one_ulp_of_libm_up_to_the_reduction_limit() {
        // A deterministic sweep: a Weyl sequence over [-1e4, 1e4], plus the points where the
        // reduction is hardest (multiples of pi/2) and tiny angles.
        let mut worst = 0;
        let mut check = |x: f64| {
            let (s, c) = sin_cos_reduced(x);
            let (ls, lc) = libm::sincos(x);
            worst = worst.max(ulps(s, ls)).max(ulps(c, lc));
        };
        let mut u = 0.5f64;
        for _ in 0..200_000 {
            u = (u + 0.618_033_988_749_894_8) % 1.0;
            check((2.0 * u - 1.0) * 1.0e4);
            // And up to the reduction's limit, where the kernel still runs.
            check((2.0 * u - 1.0) * REDUCTION_LIMIT);
        }
        for k in -6366i32..=6366 {
            let x = f64::from(k) * core::f64::consts::FRAC_PI_2;
            check(x);
            check(f64::from_bits(x.to_bits() + 1));
        }
        for e in -300..0 {
            check(libm::pow(2.0, f64::from(e)));
            check(-libm::pow(2.0, f64::from(e)) * 1.3);
        }
        check(0.0);
        check(-0.0);
        assert!(worst <= 1, "worst {worst} ulp");
    }

    #[test]
    fn falls_back_outside_the_reduction_range() {
        let x = [0.3, 2.0e6, -1.0, f64::NAN, f64::INFINITY, 1.0e300];
        let (s, c) = sin_cos_array(x);
        for i in 0..x.len() {
            let (ls, lc) = match x[i].abs() <= REDUCTION_LIMIT {
                true => sin_cos_reduced(x[i]),
                false => libm::sincos(x[i]),
            };
            assert!(s[i].to_bits() == ls.to_bits() || (s[i].is_nan() && ls.is_nan()));
            assert!(c[i].to_bits() == lc.to_bits() || (c[i].is_nan() && lc.is_nan()));
        }
        let (s, c) = sin_cos_array([1.0, -2.5, 3.0e4]);
        for (i, x) in [1.0f64, -2.5, 3.0e4].into_iter().enumerate() {
            let (ls, lc) = libm::sincos(x);
            assert!(ulps(s[i], ls) <= 1 && ulps(c[i], lc) <= 1, "{x}");
        }
    }
}
