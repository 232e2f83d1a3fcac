//! Float functions that `core` lacks: std's where the `std` feature is on, `libm`'s
//! otherwise, for the monitors and the joint-space code. Generated code takes its sines and
//! cosines from [`Real`](crate::Real) instead (the kernel of [`trig`](crate::trig)).

#[cfg(feature = "std")]
mod imp {
    #[inline(always)]
    pub fn sin_cos(x: f64) -> (f64, f64) {
        x.sin_cos()
    }
    #[inline(always)]
    pub fn sqrt(x: f64) -> f64 {
        x.sqrt()
    }
    #[inline(always)]
    pub fn sin(x: f64) -> f64 {
        x.sin()
    }
    #[inline(always)]
    pub fn cos(x: f64) -> f64 {
        x.cos()
    }
    #[inline(always)]
    pub fn tanh(x: f64) -> f64 {
        x.tanh()
    }
}

#[cfg(not(feature = "std"))]
mod imp {
    #[inline(always)]
    pub fn sin_cos(x: f64) -> (f64, f64) {
        libm::sincos(x)
    }
    #[inline(always)]
    pub fn sqrt(x: f64) -> f64 {
        libm::sqrt(x)
    }
    #[inline(always)]
    pub fn sin(x: f64) -> f64 {
        libm::sin(x)
    }
    #[inline(always)]
    pub fn cos(x: f64) -> f64 {
        libm::cos(x)
    }
    #[inline(always)]
    pub fn tanh(x: f64) -> f64 {
        libm::tanh(x)
    }
}

pub use imp::{cos, sin, sin_cos, sqrt, tanh};

#[cfg(test)]
mod tests {
    #[test]
    fn agrees_with_libm() {
        for k in -200..200 {
            let x = f64::from(k) * 0.173;
            let (s, c) = super::sin_cos(x);
            let (ls, lc) = libm::sincos(x);
            assert!((s - ls).abs() <= 1e-15 && (c - lc).abs() <= 1e-15, "{x}");
            assert!((super::sin(x) - s).abs() <= 1e-15 && (super::cos(x) - c).abs() <= 1e-15);
        }
        assert_eq!(super::sqrt(2.25), 1.5);
        for k in -50..50 {
            let x = f64::from(k) * 0.137;
            assert!((super::tanh(x) - libm::tanh(x)).abs() <= 1e-15, "{x}");
        }
    }
}
