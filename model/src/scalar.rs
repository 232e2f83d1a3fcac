//! The scalar type the Newton-Euler recursion is written over: `f64` makes it the numeric
//! reference, `dh-codegen`'s symbolic `Expr` makes it record the expression graph.

use nalgebra::{Matrix3, Vector3};
use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

pub trait Scalar:
    Clone
    + Debug
    + PartialEq
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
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

    /// tanh of this value (the drives' Coulomb friction).
    fn tanh(&self) -> Self;

    /// A constant that is one of the model's inertial parameters, named in generated code
    /// (`XZ2`: link 2's J_xz about its frame's origin). Numbers ignore the name.
    #[inline]
    fn parameter(value: f64, _name: impl FnOnce() -> String) -> Self {
        Self::constant(value)
    }

    /// Gives the value a name for the generated code. Numbers ignore it (the closure is never
    /// called, so the reference pays nothing).
    #[inline]
    fn named(self, _name: impl FnOnce() -> String) -> Self {
        self
    }
}

/// Trigonometry through `dh_core::Real`: the generated code's kernel, so that the reference,
/// the generated functions and the batches below use the same sines and cosines.
impl Scalar for f64 {
    #[inline]
    fn constant(value: f64) -> Self {
        value
    }

    #[inline]
    fn sin_cos(&self) -> (Self, Self) {
        dh_core::Real::sin_cos(*self)
    }

    #[inline]
    fn tanh(&self) -> Self {
        dh_core::Real::tanh(*self)
    }
}

/// `L` states at once, SIMD across them: each lane is bit for bit the f64 recursion of its
/// state (identification's and excitation design's regressors, in batches).
impl<const L: usize> Scalar for dh_core::Lanes<L> {
    #[inline]
    fn constant(value: f64) -> Self {
        Self::splat(value)
    }

    #[inline]
    fn sin_cos(&self) -> (Self, Self) {
        dh_core::Real::sin_cos(*self)
    }

    #[inline]
    fn tanh(&self) -> Self {
        dh_core::Real::tanh(*self)
    }
}

/// A constant as a scalar.
#[inline]
pub fn c<S: Scalar>(value: f64) -> S {
    S::constant(value)
}

pub fn constant_vector<S: Scalar>(v: &Vector3<f64>) -> Vector3<S> {
    Vector3::new(c(v.x), c(v.y), c(v.z))
}

pub fn constant_matrix<S: Scalar>(m: &Matrix3<f64>) -> Matrix3<S> {
    Matrix3::from_fn(|r, k| c(m[(r, k)]))
}

/// Names each component `{name}_x`, `{name}_y`, `{name}_z` in the generated code. The name
/// is made only for the symbolic scalar: numbers never call `name`.
pub fn named<S: Scalar>(v: Vector3<S>, name: impl Fn() -> String) -> Vector3<S> {
    let [x, y, z] = [v.x.clone(), v.y.clone(), v.z.clone()];
    Vector3::new(
        x.named(|| format!("{}_x", name())),
        y.named(|| format!("{}_y", name())),
        z.named(|| format!("{}_z", name())),
    )
}

// nalgebra's own products need `Scalar + ClosedMul` bounds and would clone through
// `num_traits`; these spell out each product so the symbolic graph sees exactly these terms.

pub fn cross<S: Scalar>(a: &Vector3<S>, b: &Vector3<S>) -> Vector3<S> {
    Vector3::new(
        a.y.clone() * b.z.clone() - a.z.clone() * b.y.clone(),
        a.z.clone() * b.x.clone() - a.x.clone() * b.z.clone(),
        a.x.clone() * b.y.clone() - a.y.clone() * b.x.clone(),
    )
}

pub fn mat_vec<S: Scalar>(m: &Matrix3<S>, v: &Vector3<S>) -> Vector3<S> {
    Vector3::from_fn(|r, _| {
        m[(r, 0)].clone() * v.x.clone()
            + m[(r, 1)].clone() * v.y.clone()
            + m[(r, 2)].clone() * v.z.clone()
    })
}

pub fn mat_mul<S: Scalar>(a: &Matrix3<S>, b: &Matrix3<S>) -> Matrix3<S> {
    Matrix3::from_fn(|r, k| {
        a[(r, 0)].clone() * b[(0, k)].clone()
            + a[(r, 1)].clone() * b[(1, k)].clone()
            + a[(r, 2)].clone() * b[(2, k)].clone()
    })
}
