//! The identification's constrained least squares: minimise (x - s)^T H (x - s) over the full
//! parameters x of every body (and the sensor offset, free) with each body physically possible
//! (pseudo-inertia positive semi-definite): accelerated projected gradient (FISTA) in each
//! body's pseudo-inertia coordinates, where the constraint is a cone and projection an
//! eigenvalue clamp, as the payload estimator does for one body. Convex, so it converges to the
//! constrained optimum; bounded in steps, so its cost is too.

use dh_core::inertia::PARAMETERS;
use dh_core::pseudo_inertia::{
    clamp, coordinates, matrix_of, parameters_of, pseudo_inertia, Vector,
};
use nalgebra::{DMatrix, DVector};

/// At most this many steps.
const STEPS: usize = 20_000;

/// The constrained minimiser; `bodies` blocks of ten come first in x, then free unknowns.
/// `fixed` bodies (massless in the file) are left at `start`'s values.
pub fn constrained_solution(
    hessian: &DMatrix<f64>,
    solution: &DVector<f64>,
    bodies: usize,
    fixed: &[bool],
) -> (DVector<f64>, usize) {
    let size = solution.len();
    // T: coordinates -> parameters, block by block (identity for the free unknowns).
    let block: DMatrix<f64> = DMatrix::from_fn(PARAMETERS, PARAMETERS, |r, k| {
        let mut unit = Vector::zeros();
        unit[k] = 1.0;
        parameters_of(&matrix_of(&unit))[r]
    });
    let mut t = DMatrix::<f64>::identity(size, size);
    for b in 0..bodies {
        t.view_mut((PARAMETERS * b, PARAMETERS * b), (PARAMETERS, PARAMETERS))
            .copy_from(&block);
    }
    let h = t.transpose() * hessian * &t;
    // The largest eigenvalue, a little over: the step is 1/L.
    let lipschitz = 1.05 * h.symmetric_eigenvalues().max();
    let body = |x: &DVector<f64>, b: usize| -> Vector {
        Vector::from_iterator(x.rows(PARAMETERS * b, PARAMETERS).iter().copied())
    };
    let to_coordinates = |p: &DVector<f64>| -> DVector<f64> {
        let mut z = p.clone();
        for b in 0..bodies {
            let c = coordinates(&clamp(&pseudo_inertia(&body(p, b))));
            z.rows_mut(PARAMETERS * b, PARAMETERS).copy_from(&c);
        }
        z
    };
    let start = to_coordinates(solution);
    let feasible = |z: &DVector<f64>| -> DVector<f64> {
        let mut out = z.clone();
        for (b, &held) in fixed.iter().enumerate().take(bodies) {
            let block = if held {
                body(&start, b)
            } else {
                coordinates(&clamp(&matrix_of(&body(z, b))))
            };
            out.rows_mut(PARAMETERS * b, PARAMETERS).copy_from(&block);
        }
        out
    };
    if !(lipschitz.is_finite() && lipschitz > 0.0) {
        return (&t * &start, 0);
    }
    let target = solution.clone();
    let gradient = |z: &DVector<f64>| t.transpose() * (hessian * (&t * z - &target));
    let mut x = start.clone();
    let mut y = x.clone();
    let mut step = 1.0f64;
    let mut steps = 0;
    for _ in 0..STEPS {
        steps += 1;
        let next = feasible(&(&y - gradient(&y) / lipschitz));
        let next_step = 0.5 * (1.0 + (1.0 + 4.0 * step * step).sqrt());
        y = &next + (&next - &x) * ((step - 1.0) / next_step);
        let moved = (&next - &x).norm();
        x = next;
        step = next_step;
        if moved <= 1e-12 * x.norm().max(1e-300) {
            break;
        }
    }
    (&t * x, steps)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dh_core::pseudo_inertia::physically_possible;

    /// An impossible body (a disc whose largest moment breaks the triangle inequality) and a
    /// free unknown: the constrained optimum is possible, no worse than the plain clamp, and
    /// leaves the free unknown where the unconstrained solution had it.
    #[test]
    fn the_constrained_optimum_is_possible_and_beats_the_clamp() {
        let mut s = DVector::zeros(PARAMETERS + 1);
        // m = 2, h = 0, J = diag(0.1, 0.1, 0.3): 0.3 > 0.1 + 0.1.
        for (k, v) in [(0, 2.0), (4, 0.1), (7, 0.1), (9, 0.3), (10, 7.0)] {
            s[k] = v;
        }
        let weights = DVector::from_fn(PARAMETERS + 1, |k, _| 1.0 + k as f64);
        let h = DMatrix::from_diagonal(&weights);
        let (x, steps) = constrained_solution(&h, &s, 1, &[false]);
        let body = Vector::from_iterator(x.rows(0, PARAMETERS).iter().copied());
        assert!(physically_possible(&body), "{body:?}");
        assert!((x[10] - 7.0).abs() < 1e-9 && steps < STEPS);
        let cost = |p: &DVector<f64>| ((p - &s).transpose() * &h * (p - &s))[0];
        let mut clamped = s.clone();
        let projected = dh_core::pseudo_inertia::project(&Vector::from_iterator(
            s.rows(0, PARAMETERS).iter().copied(),
        ));
        clamped.rows_mut(0, PARAMETERS).copy_from(&projected);
        assert!(
            cost(&x) <= cost(&clamped) + 1e-12,
            "{} vs {}",
            cost(&x),
            cost(&clamped)
        );
    }
}
