//! Joint-space dynamics, from the one Newton-Euler recursion (over any [`Scalar`], so that the
//! generator records straight-line code from these functions too): the mass matrix (the
//! torques of a unit acceleration of each joint, at rest and without gravity), the bias and
//! gravity torques (the torques at zero acceleration), and forward dynamics by a straight-line
//! LDL^T factorisation of the symmetric positive definite mass matrix.

use crate::chain::Chain;
use crate::newton_euler::{inverse_dynamics, inverse_dynamics_with_payload};
use crate::scalar::Scalar;
use dh_core::inertia::PARAMETERS;
use nalgebra::Vector3;

/// A payload's ten parameters about {N} and the depth it is regrouped to (see
/// [`inverse_dynamics_with_payload`]); `None`: nothing carried.
pub type Carried<'a, S> = Option<(&'a [S; PARAMETERS], usize)>;

fn torques<S: Scalar>(chain: &Chain, q: &[S], qd: &[S], qdd: &[S], payload: Carried<S>) -> Vec<S> {
    match payload {
        Some((p, depth)) => inverse_dynamics_with_payload(chain, q, qd, qdd, p, depth),
        None => inverse_dynamics(chain, q, qd, qdd),
    }
    .joint_torques
}

/// M(q), row by row: column j is the joint torques of a unit acceleration of joint j with the
/// robot at rest and no gravity. Of each column only the entries on and below the diagonal are
/// taken (they need only the links from joint j out) and mirrored, so M is exactly symmetric.
pub fn mass_matrix<S: Scalar>(chain: &Chain, q: &[S], payload: Carried<S>) -> Vec<Vec<S>> {
    let n = chain.dof();
    let mut still = chain.clone();
    still.gravity = Vector3::zeros();
    let zeros = vec![S::zero(); n];
    let mut m = vec![vec![S::zero(); n]; n];
    for j in 0..n {
        let mut unit = zeros.clone();
        unit[j] = S::one();
        let column = torques(&still, q, &zeros, &unit, payload);
        for (i, value) in column.into_iter().enumerate().skip(j) {
            m[i][j] = value.clone();
            m[j][i] = value;
        }
    }
    m
}

/// Coriolis, centrifugal and gravity torques: the joint torques at zero acceleration.
pub fn bias_torques<S: Scalar>(chain: &Chain, q: &[S], qd: &[S], payload: Carried<S>) -> Vec<S> {
    torques(chain, q, qd, &vec![S::zero(); chain.dof()], payload)
}

/// The torques that hold the robot still against gravity.
pub fn gravity_torques<S: Scalar>(chain: &Chain, q: &[S], payload: Carried<S>) -> Vec<S> {
    let zeros = vec![S::zero(); chain.dof()];
    torques(chain, q, &zeros, &zeros, payload)
}

/// The accelerations that torques `tau` give: M(q) qdd = tau - bias(q, qd), solved by an LDL^T
/// factorisation written out entry by entry (no pivoting: M is symmetric positive definite
/// for any physically possible robot with a moving mass on every joint).
pub fn forward_dynamics<S: Scalar>(
    chain: &Chain,
    q: &[S],
    qd: &[S],
    tau: &[S],
    payload: Carried<S>,
) -> Vec<S> {
    let n = chain.dof();
    let m = mass_matrix(chain, q, payload);
    let bias = bias_torques(chain, q, qd, payload);
    // L (unit lower triangular, below the diagonal) and D, with L_jk D_k kept for reuse.
    let mut l = vec![vec![S::zero(); n]; n];
    let mut ld = vec![vec![S::zero(); n]; n];
    let mut d = vec![S::zero(); n];
    for j in 0..n {
        let mut dj = m[j][j].clone();
        for k in 0..j {
            dj -= l[j][k].clone() * ld[j][k].clone();
        }
        d[j] = dj;
        for i in j + 1..n {
            let mut v = m[i][j].clone();
            for k in 0..j {
                v -= l[i][k].clone() * ld[j][k].clone();
            }
            ld[i][j] = v.clone();
            l[i][j] = v / d[j].clone();
        }
    }
    // L y = tau - bias, D z = y, L^T x = z.
    let mut y: Vec<S> = tau
        .iter()
        .zip(&bias)
        .map(|(t, b)| t.clone() - b.clone())
        .collect();
    for i in 0..n {
        for k in 0..i {
            let term = l[i][k].clone() * y[k].clone();
            y[i] -= term;
        }
    }
    let mut x: Vec<S> = y.into_iter().zip(&d).map(|(y, d)| y / d.clone()).collect();
    for i in (0..n).rev() {
        for k in i + 1..n {
            let term = l[k][i].clone() * x[k].clone();
            x[i] -= term;
        }
    }
    x
}
