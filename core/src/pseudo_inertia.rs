//! The pseudo-inertia of a body's ten inertial parameters (Wensing, Kim and Slotine): a
//! symmetric 4 x 4 matrix that is positive semi-definite exactly when the parameters are those
//! of a physically possible body, and the coordinates in which projecting onto such bodies is
//! an eigenvalue clamp. Shared by the payload estimator and the identification of links.

use crate::inertia::PARAMETERS;
use nalgebra::{Matrix4, SVector};

/// A body's ten parameters (the layout of `inertia::inertial_parameters`).
pub type Vector = SVector<f64, PARAMETERS>;

/// The pseudo-inertia [[S, h], [h^T, m]] with S = tr(J)/2 E - J: positive semi-definite exactly
/// when the parameters are those of a physically possible body (Wensing, Kim and Slotine).
pub fn pseudo_inertia(p: &Vector) -> Matrix4<f64> {
    let half_trace = 0.5 * (p[4] + p[7] + p[9]);
    let (jxx, jxy, jxz, jyy, jyz, jzz) = (p[4], p[5], p[6], p[7], p[8], p[9]);
    Matrix4::new(
        half_trace - jxx,
        -jxy,
        -jxz,
        p[1],
        -jxy,
        half_trace - jyy,
        -jyz,
        p[2],
        -jxz,
        -jyz,
        half_trace - jzz,
        p[3],
        p[1],
        p[2],
        p[3],
        p[0],
    )
}

/// The parameters of a pseudo-inertia: m, h, and J = tr(S) E - S.
pub fn parameters_of(p: &Matrix4<f64>) -> Vector {
    let trace = p[(0, 0)] + p[(1, 1)] + p[(2, 2)];
    Vector::from([
        p[(3, 3)],
        p[(0, 3)],
        p[(1, 3)],
        p[(2, 3)],
        trace - p[(0, 0)],
        -p[(0, 1)],
        -p[(0, 2)],
        trace - p[(1, 1)],
        -p[(1, 2)],
        trace - p[(2, 2)],
    ])
}

pub fn physically_possible(p: &Vector) -> bool {
    p.iter().all(|v| v.is_finite())
        && p[0] > 0.0
        && pseudo_inertia(p)
            .symmetric_eigenvalues()
            .iter()
            .all(|&e| e >= 0.0)
}

/// The nearest matrix (Frobenius) to a symmetric `p` whose eigenvalues are at least a hair
/// above zero: strictly inside the positive semi-definite cone.
pub fn clamp(p: &Matrix4<f64>) -> Matrix4<f64> {
    let eigen = p.symmetric_eigen();
    let largest = eigen.eigenvalues.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    let floor = 1e-12 * largest.max(f64::MIN_POSITIVE);
    let clamped = eigen.eigenvalues.map(|e| e.max(floor));
    let v = eigen.eigenvectors;
    v * Matrix4::from_diagonal(&clamped) * v.transpose()
}

/// The parameters of the nearest physically possible body (pseudo-inertia, Frobenius).
pub fn project(p: &Vector) -> Vector {
    parameters_of(&clamp(&pseudo_inertia(p)))
}

/// The ten coordinates of a symmetric 4 x 4 matrix in an orthonormal basis (Frobenius): the
/// diagonal, and sqrt(2) times each entry above it. Projection onto the positive semi-definite
/// matrices is Euclidean in them.
pub const PAIRS: [(usize, usize); PARAMETERS] = [
    (0, 0),
    (1, 1),
    (2, 2),
    (3, 3),
    (0, 1),
    (0, 2),
    (0, 3),
    (1, 2),
    (1, 3),
    (2, 3),
];

pub fn coordinates(p: &Matrix4<f64>) -> Vector {
    Vector::from_fn(|k, _| {
        let (a, b) = PAIRS[k];
        match a == b {
            true => p[(a, b)],
            false => core::f64::consts::SQRT_2 * p[(a, b)],
        }
    })
}

pub fn matrix_of(x: &Vector) -> Matrix4<f64> {
    let mut p = Matrix4::zeros();
    for (k, &(a, b)) in PAIRS.iter().enumerate() {
        let v = match a == b {
            true => x[k],
            false => x[k] / core::f64::consts::SQRT_2,
        };
        p[(a, b)] = v;
        p[(b, a)] = v;
    }
    p
}
