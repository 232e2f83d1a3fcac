//! The scalar type the Newton-Euler recursion is written over: `f64` makes it the numeric
//! reference, [`crate::symbolic::Expr`] makes it record the expression graph.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Mul, MulAssign, Neg, Sub, SubAssign};

pub trait Scalar:
    Clone
    + Debug
    + PartialEq
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + num_traits::Zero
    + num_traits::One
{
    fn constant(value: f64) -> Self;

    /// (sin, cos) of this value.
    fn sin_cos(&self) -> (Self, Self);

    /// Gives the value a name for the generated code. Numbers ignore it (the closure is never
    /// called, so the reference pays nothing).
    #[inline]
    fn named(self, _name: impl FnOnce() -> String) -> Self {
        self
    }
}

impl Scalar for f64 {
    #[inline]
    fn constant(value: f64) -> Self {
        value
    }

    #[inline]
    fn sin_cos(&self) -> (Self, Self) {
        f64::sin_cos(*self)
    }
}
