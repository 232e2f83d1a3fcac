//! Physically consistent least squares: minimise 1/2 |D d - c|^2 + 1/2 |L d|^2 over the
//! unknowns d (each body's ten parameters' change from the file, then free unknowns), subject
//! to linear equalities E d = e (what is held), every free body's pseudo-inertia positive
//! semi-definite, and some scalar unknowns non-negative (a drive's armature and friction;
//! their barrier is -log of the value). A log-det barrier is followed down its central path by Newton steps (Wensing,
//! Kim and Slotine's constraint, solved as an interior point would). Each Newton step is itself
//! a least-squares problem, the data, the prior and the barrier's square root stacked, solved
//! by QR: the barrier's Hessian tr(P^-1 E_k P^-1 E_l) is |C^-1 E C^-T|^2 with P = C C^T. So
//! an ill-conditioned excitation costs digits once, not twice, and steps do not stall where
//! the data are sharp and the prior is soft (a first-order method's weakness).

use super::square_root::triangular_factor;
use dh_core::inertia::PARAMETERS;
use dh_core::pseudo_inertia::{coordinates, pseudo_inertia, Vector};
use dh_model::base_parameters::independent_columns;
use nalgebra::{Cholesky, DMatrix, DVector, Matrix4, U4};

/// The hair by which a non-negative unknown whose file value is zero may dip below it.
const SCALAR_MARGIN: f64 = 1e-12;

/// Newton steps per barrier weight, and barrier weights, at most.
const NEWTON_STEPS: usize = 60;
const BARRIER_STAGES: usize = 40;

/// The problem; the first `bodies.len()` blocks of ten unknowns are bodies.
pub struct Problem<'a> {
    pub data: &'a DMatrix<f64>,
    pub target: &'a DVector<f64>,
    /// The diagonal of L (zero where there is no prior).
    pub prior: &'a DVector<f64>,
    pub equalities: &'a DMatrix<f64>,
    pub equal_to: &'a DVector<f64>,
    /// Each body's parameters in the file (d = 0).
    pub nominal: &'a [Vector],
    /// Whether each body is under the constraint (a held body is held by the equalities).
    pub free: &'a [bool],
    /// Unknowns that must stay >= 0, each with its value at d = 0 (the file's).
    pub nonnegative: &'a [(usize, f64)],
    /// A point to start the barrier from where the equalities' own (their least-norm point)
    /// is not strictly possible (a declared total mass spread evenly over the masses may leave a
    /// light link with too little of it): used if it meets the equalities and is possible.
    pub start: Option<&'a DVector<f64>>,
}

pub struct Solution {
    pub delta: DVector<f64>,
    /// Newton steps taken under the barrier, or `None` when the least-squares solution was
    /// already physically possible.
    pub barrier_steps: Option<usize>,
}

/// The affine set E d = e as a particular point and an orthonormal basis of its directions:
/// with E's independent rows E_I, the full Q of the QR factorisation of [E_I^T | I] has
/// range(E_I^T) in its first columns and the null space of E in the rest, orthogonal to
/// rounding.
fn affine_set(problem: &Problem) -> (DVector<f64>, DMatrix<f64>) {
    let n = problem.data.ncols();
    let transposed = problem.equalities.transpose();
    let (rows, _) = independent_columns(&transposed, 0..transposed.ncols(), 1e-10);
    let m = rows.len();
    if m == 0 {
        return (DVector::zeros(n), DMatrix::identity(n, n));
    }
    let mut augmented = DMatrix::zeros(n, m + n);
    for (k, &r) in rows.iter().enumerate() {
        augmented.column_mut(k).copy_from(&transposed.column(r));
    }
    augmented
        .columns_mut(m, n)
        .copy_from(&DMatrix::identity(n, n));
    let qr = augmented.qr();
    let q = qr.q();
    let r = qr.r();
    // d = Q_1 y with R_11^T y = e_I: the particular point in range(E_I^T).
    let upper = r.view((0, 0), (m, m)).clone_owned();
    let e = DVector::from_iterator(m, rows.iter().map(|&k| problem.equal_to[k]));
    let y = upper
        .transpose()
        .solve_lower_triangular(&e)
        .unwrap_or_else(|| DVector::zeros(m));
    let particular = q.columns(0, m) * y;
    (particular, q.columns(m, n - m).clone_owned())
}

/// Each free body's pseudo-inertia at d, relaxed by its margin.
struct Barrier {
    /// (body, margin): the barrier keeps P + margin I positive definite. The margin is zero
    /// where the file's body is strictly possible; where it lies on the boundary (a point mass,
    /// a rod) or beyond it by rounding, a hair (1e-10 of the body) or the file's own violation,
    /// so that the file is a strictly feasible start.
    bodies: Vec<(usize, f64)>,
    /// (unknown, its value at d = 0 plus a margin): the barrier keeps the sum positive. The
    /// margin is a hair where the file's value is zero (no friction in the file), so that the
    /// file is a strictly feasible start.
    scalars: Vec<(usize, f64)>,
    /// The pseudo-inertia of each parameter's unit vector (P is linear in the parameters).
    units: [Matrix4<f64>; PARAMETERS],
}

/// The barrier's terms at one d: each body's Cholesky factor and each scalar's value.
struct Interior {
    factors: Vec<Cholesky<f64, U4>>,
    scalars: Vec<f64>,
}

impl Barrier {
    fn new(problem: &Problem) -> Barrier {
        let bodies = problem
            .free
            .iter()
            .enumerate()
            .filter(|&(_, &free)| free)
            .map(|(b, _)| {
                let eigen = pseudo_inertia(&problem.nominal[b]).symmetric_eigenvalues();
                let (smallest, largest) = (eigen.min(), eigen.max().abs());
                let margin = if smallest > 1e-12 * largest {
                    0.0
                } else {
                    (1e-10 * largest).max(-1.5 * smallest)
                };
                (b, margin)
            })
            .collect();
        let scalars = problem
            .nonnegative
            .iter()
            .map(|&(k, value)| (k, if value > 0.0 { value } else { SCALAR_MARGIN }))
            .collect();
        Barrier {
            bodies,
            scalars,
            units: core::array::from_fn(|k| {
                let mut unit = Vector::zeros();
                unit[k] = 1.0;
                pseudo_inertia(&unit)
            }),
        }
    }

    /// Body b's relaxed pseudo-inertia at d.
    fn matrix(&self, problem: &Problem, d: &DVector<f64>, b: usize, margin: f64) -> Matrix4<f64> {
        let p = problem.nominal[b] + d.fixed_rows::<PARAMETERS>(PARAMETERS * b);
        pseudo_inertia(&p) + Matrix4::identity() * margin
    }

    /// The Cholesky factor of every body's relaxed pseudo-inertia and every scalar's relaxed
    /// value, or `None` outside.
    fn interior(&self, problem: &Problem, d: &DVector<f64>) -> Option<Interior> {
        let factors = self
            .bodies
            .iter()
            .map(|&(b, margin)| self.matrix(problem, d, b, margin).cholesky())
            .collect::<Option<Vec<_>>>()?;
        let scalars = self
            .scalars
            .iter()
            .map(|&(k, start)| Some(start + d[k]).filter(|v| *v > 0.0))
            .collect::<Option<Vec<_>>>()?;
        Some(Interior { factors, scalars })
    }

    /// -sum log det - sum log value.
    fn value(interior: &Interior) -> f64 {
        let bodies: f64 = interior
            .factors
            .iter()
            .map(|f| -2.0 * f.l().diagonal().iter().map(|v| v.ln()).sum::<f64>())
            .sum();
        bodies - interior.scalars.iter().map(|v| v.ln()).sum::<f64>()
    }
}

fn quadratic(problem: &Problem, d: &DVector<f64>) -> f64 {
    let data = (problem.data * d - problem.target).norm_squared();
    let prior = problem.prior.component_mul(d).norm_squared();
    0.5 * (data + prior)
}

/// The step over the basis minimising the stacked rows `[rows | right]` (QR), zero where a
/// direction has no curvature.
fn least_squares_step(rows: &DMatrix<f64>, right: &DVector<f64>) -> DVector<f64> {
    let dim = rows.ncols();
    let mut augmented = DMatrix::zeros(rows.nrows(), dim + 1);
    augmented.columns_mut(0, dim).copy_from(rows);
    augmented.column_mut(dim).copy_from(right);
    let r = triangular_factor(&augmented);
    let largest = (0..dim).fold(0.0f64, |m, k| m.max(r[(k, k)].abs()));
    let mut x = DVector::zeros(dim);
    for k in (0..dim).rev() {
        let diagonal = r[(k, k)];
        if diagonal.abs() <= 1e-14 * largest {
            continue;
        }
        let mut v = r[(k, dim)];
        for j in k + 1..dim {
            v -= r[(k, j)] * x[j];
        }
        x[k] = v / diagonal;
    }
    x
}

/// The data's and the prior's rows over the basis, and their right side at d.
fn quadratic_rows(
    problem: &Problem,
    basis: &DMatrix<f64>,
    d: &DVector<f64>,
) -> (DMatrix<f64>, DVector<f64>) {
    let data = problem.data * basis;
    let with_prior: Vec<usize> = (0..problem.prior.len())
        .filter(|&k| problem.prior[k] > 0.0)
        .collect();
    let rows = data.nrows() + with_prior.len();
    let mut a = DMatrix::zeros(rows, basis.ncols());
    let mut b = DVector::zeros(rows);
    a.rows_mut(0, data.nrows()).copy_from(&data);
    b.rows_mut(0, data.nrows())
        .copy_from(&(problem.target - problem.data * d));
    for (i, &k) in with_prior.iter().enumerate() {
        let row = data.nrows() + i;
        let weight = problem.prior[k];
        a.row_mut(row).copy_from(&(basis.row(k) * weight));
        b[row] = -weight * d[k];
    }
    (a, b)
}

/// The constrained minimiser.
pub fn solve(problem: &Problem) -> Result<Solution, String> {
    let (particular, basis) = affine_set(problem);
    let barrier = Barrier::new(problem);
    // Without the constraint first: when every body is possible, that is the answer.
    let (a, b) = quadratic_rows(problem, &basis, &particular);
    let free_solution = &particular + &basis * least_squares_step(&a, &b);
    let possible = barrier.bodies.iter().all(|&(body, _)| {
        dh_core::pseudo_inertia::physically_possible(
            &(problem.nominal[body] + free_solution.fixed_rows::<PARAMETERS>(PARAMETERS * body)),
        )
    }) && problem
        .nonnegative
        .iter()
        .all(|&(k, value)| value + free_solution[k] >= 0.0);
    if possible {
        return Ok(Solution {
            delta: free_solution,
            barrier_steps: None,
        });
    }
    let meets = |x: &DVector<f64>| {
        let miss = problem.equalities * x - problem.equal_to;
        miss.amax() <= 1e-9 * (1.0 + problem.equal_to.amax())
    };
    let start = problem
        .start
        .filter(|s| meets(s) && barrier.interior(problem, s).is_some());
    let mut d = start.cloned().unwrap_or(particular);
    let mut interior = barrier.interior(problem, &d).ok_or(
        "the held parameters (a declared total mass, massless links) leave the file's bodies \
         physically impossible",
    )?;
    // The barrier's weight starts at the file's excess over the unconstrained optimum (per
    // unit of the barrier's degree) and falls until the gap it leaves, degree * mu, is a
    // millionth of a unit of chi-square (or of rounding, on noise-free data).
    let degree = 4.0 * barrier.bodies.len() as f64 + barrier.scalars.len() as f64;
    let optimum = quadratic(problem, &free_solution);
    let mut mu = ((quadratic(problem, &d) - optimum) / degree).max(1e-3);
    let gap = 1e-6f64.max(1e-12 * optimum);
    let mut steps = 0;
    for _ in 0..BARRIER_STAGES {
        for _ in 0..NEWTON_STEPS {
            let (mut a, mut b) = quadratic_rows(problem, &basis, &d);
            let root = mu.sqrt();
            let dim = basis.ncols();
            let extra = PARAMETERS * barrier.bodies.len() + barrier.scalars.len();
            let top = a.nrows();
            a = a.resize_vertically(top + extra, 0.0);
            b = b.resize_vertically(top + extra, 0.0);
            let identity = coordinates(&Matrix4::identity());
            for (i, (&(body, _), factor)) in
                barrier.bodies.iter().zip(&interior.factors).enumerate()
            {
                let inverse_l = factor
                    .l()
                    .try_inverse()
                    .ok_or("a pseudo-inertia factor is singular")?;
                // Column k: C^-1 E_k C^-T in coordinates; over the basis via body b's rows.
                let block = DMatrix::from_fn(PARAMETERS, PARAMETERS, |r, k| {
                    coordinates(&(inverse_l * barrier.units[k] * inverse_l.transpose()))[r]
                });
                let over_basis = block * basis.rows(PARAMETERS * body, PARAMETERS) * root;
                a.view_mut((top + PARAMETERS * i, 0), (PARAMETERS, dim))
                    .copy_from(&over_basis);
                b.rows_mut(top + PARAMETERS * i, PARAMETERS)
                    .copy_from(&(identity * root));
            }
            // A scalar's -mu log v: gradient -mu / v, curvature mu / v^2, as one row.
            let below = top + PARAMETERS * barrier.bodies.len();
            for (i, (&(k, _), value)) in barrier.scalars.iter().zip(&interior.scalars).enumerate() {
                a.row_mut(below + i)
                    .copy_from(&(basis.row(k) * (root / value)));
                b[below + i] = root;
            }
            let direction = &basis * least_squares_step(&a, &b);
            // The directional derivative of the objective along the step.
            let gradient_along = {
                let data = (problem.data * &d - problem.target).dot(&(problem.data * &direction));
                let prior = problem
                    .prior
                    .component_mul(&d)
                    .dot(&problem.prior.component_mul(&direction));
                let logs: f64 = barrier
                    .scalars
                    .iter()
                    .zip(&interior.scalars)
                    .map(|(&(k, _), value)| direction[k] / value)
                    .sum();
                let log_det: f64 = barrier
                    .bodies
                    .iter()
                    .zip(&interior.factors)
                    .map(|(&(body, _), factor)| {
                        let change = pseudo_inertia(
                            &direction
                                .fixed_rows::<PARAMETERS>(PARAMETERS * body)
                                .into_owned(),
                        );
                        (factor.inverse() * change).trace()
                    })
                    .sum();
                data + prior - mu * (log_det + logs)
            };
            let objective = quadratic(problem, &d) + mu * Barrier::value(&interior);
            if -gradient_along <= 1e-3 * gap + 1e-13 * objective.abs() {
                break;
            }
            let mut t = 1.0;
            let mut accepted = false;
            while t > 1e-12 {
                let candidate = &d + &direction * t;
                if let Some(next) = barrier.interior(problem, &candidate) {
                    let value = quadratic(problem, &candidate) + mu * Barrier::value(&next);
                    if value <= objective + 0.25 * t * gradient_along {
                        d = candidate;
                        interior = next;
                        accepted = true;
                        break;
                    }
                }
                t *= 0.5;
            }
            steps += 1;
            if !accepted {
                break;
            }
        }
        if degree * mu < gap {
            break;
        }
        mu *= 0.05;
    }
    Ok(Solution {
        delta: d,
        barrier_steps: Some(steps),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use dh_core::pseudo_inertia::physically_possible;

    /// An impossible body (a disc whose largest moment breaks the triangle inequality) and a
    /// free unknown: the constrained optimum is possible, no worse than the plain projection,
    /// leaves the free unknown where the data have it, and lies on the boundary (the data pull
    /// outside).
    #[test]
    fn the_constrained_optimum_is_possible_and_beats_the_projection() {
        // The file: m = 2, J = diag(0.2, 0.2, 0.3) (possible). The data ask for J_zz = 0.5.
        let nominal = Vector::from([2.0, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.2, 0.0, 0.3]);
        let wanted = [(0, 0.0), (4, -0.1), (7, -0.1), (9, 0.2), (10, 7.0)];
        let weights = DVector::from_fn(PARAMETERS + 1, |k, _| 1.0 + k as f64);
        let data = DMatrix::from_diagonal(&weights);
        let mut target = DVector::zeros(PARAMETERS + 1);
        for (k, v) in wanted {
            target[k] = weights[k] * v;
        }
        let problem = Problem {
            data: &data,
            target: &target,
            prior: &DVector::zeros(PARAMETERS + 1),
            equalities: &DMatrix::zeros(0, PARAMETERS + 1),
            equal_to: &DVector::zeros(0),
            nominal: &[nominal],
            free: &[true],
            nonnegative: &[],
            start: None,
        };
        let solution = solve(&problem).unwrap();
        assert!(solution.barrier_steps.is_some());
        let d = &solution.delta;
        let body = nominal + d.fixed_rows::<PARAMETERS>(0);
        // Possible to within the barrier's hair.
        let smallest = pseudo_inertia(&body).symmetric_eigenvalues().min();
        assert!(smallest > -1e-9 && smallest < 1e-5, "{smallest}");
        assert!((d[10] - 7.0).abs() < 1e-9);
        let cost = |x: &DVector<f64>| (&data * x - &target).norm_squared();
        let mut projected = d.clone();
        let wanted_body =
            nominal + Vector::from_iterator((0..PARAMETERS).map(|k| target[k] / weights[k]));
        let onto = dh_core::pseudo_inertia::project(&wanted_body);
        projected
            .rows_mut(0, PARAMETERS)
            .copy_from(&(onto - nominal));
        assert!(physically_possible(&onto));
        assert!(
            cost(d) <= cost(&projected) + 1e-9,
            "{} vs {}",
            cost(d),
            cost(&projected)
        );
    }

    /// Held by an equality, a parameter keeps its value; the rest follows the data.
    #[test]
    fn equalities_hold() {
        let nominal = Vector::from([2.0, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.2, 0.0, 0.3]);
        let data = DMatrix::identity(PARAMETERS, PARAMETERS);
        let mut target = DVector::zeros(PARAMETERS);
        target[0] = 0.5;
        target[4] = 0.01;
        let mut equalities = DMatrix::zeros(1, PARAMETERS);
        equalities[(0, 0)] = 1.0;
        let problem = Problem {
            data: &data,
            target: &target,
            prior: &DVector::zeros(PARAMETERS),
            equalities: &equalities,
            equal_to: &DVector::from_element(1, 0.25),
            nominal: &[nominal],
            free: &[true],
            nonnegative: &[],
            start: None,
        };
        let solution = solve(&problem).unwrap();
        assert!((solution.delta[0] - 0.25).abs() < 1e-12);
        assert!((solution.delta[4] - 0.01).abs() < 1e-12);
        assert!(solution.barrier_steps.is_none());
    }

    /// A non-negative scalar that the data pull below zero stops at zero; the body beside it,
    /// possible and fixed by the data, is left where they have it.
    #[test]
    fn a_non_negative_scalar_stops_at_zero() {
        let nominal = Vector::from([2.0, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.2, 0.0, 0.3]);
        let data = DMatrix::identity(PARAMETERS + 1, PARAMETERS + 1);
        let mut target = DVector::zeros(PARAMETERS + 1);
        target[0] = 0.1;
        // The file's value 0.2, the data's 0.2 - 0.7 = -0.5.
        target[PARAMETERS] = -0.7;
        let problem = Problem {
            data: &data,
            target: &target,
            prior: &DVector::zeros(PARAMETERS + 1),
            equalities: &DMatrix::zeros(0, PARAMETERS + 1),
            equal_to: &DVector::zeros(0),
            nominal: &[nominal],
            free: &[true],
            nonnegative: &[(PARAMETERS, 0.2)],
            start: None,
        };
        let solution = solve(&problem).unwrap();
        assert!(solution.barrier_steps.is_some());
        let value = 0.2 + solution.delta[PARAMETERS];
        assert!((0.0..1e-6).contains(&value), "{value}");
        assert!(
            (solution.delta[0] - 0.1).abs() < 1e-6,
            "{}",
            solution.delta[0]
        );
    }
}
