//! Dual numbers `a + b e` with `e^2 = 0`: a [`Scalar`] that carries a first derivative
//! through every operation exactly (forward-mode differentiation), so that any function
//! written over [`Scalar`] (the recursion, each generated function's recording) gives its
//! derivative along a direction without finite differences. With `q = (q(t), qd(t))` and
//! `qd = (qd(t), qdd(t))`, a recording's derivative parts are its outputs' time derivatives
//! along that trajectory, to rounding.

use crate::scalar::Scalar;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A value and its derivative along one direction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dual {
    pub value: f64,
    pub derivative: f64,
}

impl Dual {
    pub const fn new(value: f64, derivative: f64) -> Dual {
        Dual { value, derivative }
    }

    /// Each value of `values` with the derivative of the same index in `derivatives`.
    pub fn zip(values: &[f64], derivatives: &[f64]) -> Vec<Dual> {
        (values.iter().zip(derivatives))
            .map(|(&v, &d)| Dual::new(v, d))
            .collect()
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, b: Dual) -> Dual {
        Dual::new(self.value + b.value, self.derivative + b.derivative)
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, b: Dual) -> Dual {
        Dual::new(self.value - b.value, self.derivative - b.derivative)
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, b: Dual) -> Dual {
        Dual::new(
            self.value * b.value,
            self.derivative * b.value + self.value * b.derivative,
        )
    }
}

impl Div for Dual {
    type Output = Dual;
    fn div(self, b: Dual) -> Dual {
        let value = self.value / b.value;
        Dual::new(value, (self.derivative - value * b.derivative) / b.value)
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual::new(-self.value, -self.derivative)
    }
}

impl AddAssign for Dual {
    fn add_assign(&mut self, b: Dual) {
        *self = *self + b;
    }
}

impl SubAssign for Dual {
    fn sub_assign(&mut self, b: Dual) {
        *self = *self - b;
    }
}

impl MulAssign for Dual {
    fn mul_assign(&mut self, b: Dual) {
        *self = *self * b;
    }
}

impl num_traits::Zero for Dual {
    fn zero() -> Dual {
        Dual::new(0.0, 0.0)
    }
    fn is_zero(&self) -> bool {
        self.value == 0.0 && self.derivative == 0.0
    }
}

impl num_traits::One for Dual {
    fn one() -> Dual {
        Dual::new(1.0, 0.0)
    }
}

/// Values through the f64 scalar's own functions, so a dual's value is the f64 recursion's.
impl Scalar for Dual {
    fn constant(value: f64) -> Dual {
        Dual::new(value, 0.0)
    }

    fn sin_cos(&self) -> (Dual, Dual) {
        let (s, c) = Scalar::sin_cos(&self.value);
        (
            Dual::new(s, c * self.derivative),
            Dual::new(c, -s * self.derivative),
        )
    }

    fn tanh(&self) -> Dual {
        let t = Scalar::tanh(&self.value);
        Dual::new(t, (1.0 - t * t) * self.derivative)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each rule against the derivative of a function known in closed form.
    #[test]
    fn derivatives_follow_the_rules() {
        let x = Dual::new(0.7, 1.0);
        let f = |x: Dual| {
            let (s, c) = x.sin_cos();
            s * c / (x * x + Dual::constant(1.0)) - x.tanh() + Dual::constant(3.0) * x
        };
        let v = 0.7f64;
        let expected = (2.0 * v).cos() / (v * v + 1.0)
            - (v.sin() * v.cos()) * 2.0 * v / ((v * v + 1.0) * (v * v + 1.0))
            - (1.0 - v.tanh() * v.tanh())
            + 3.0;
        let y = f(x);
        assert!((y.value - (v.sin() * v.cos() / (v * v + 1.0) - v.tanh() + 3.0 * v)).abs() < 1e-15);
        assert!(
            (y.derivative - expected).abs() < 1e-14,
            "{y:?} vs {expected}"
        );
        // The compound assignments, on values exact in binary.
        let a = Dual::new(0.75, 1.0);
        let mut z = a;
        z -= Dual::new(0.25, 0.5);
        z *= Dual::new(2.0, 0.0);
        z += -a;
        assert_eq!(z, Dual::new(0.25, 0.0));
    }
}
