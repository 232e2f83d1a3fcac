//! Excitation trajectories for identification: per joint a periodic finite Fourier series,
//! q_j(t) = c_j + sum_l (a_jl sin(l w t) + b_jl cos(l w t)), w = 2 pi / period, kept within the
//! joint's limits (position range, velocity, acceleration) and chosen so that the base
//! regressor stacked over one period scores as well as the search finds on the [`Criterion`]
//! (its condition number, or the information it carries): random candidates, then a (1+1)
//! evolution strategy around the best. Periodic, so a log of several periods can be averaged,
//! and smooth, so that q, qd and qdd are exact functions of t.

use dh_model::base_parameters::{base_parameters, full_regressors};
use dh_model::chain::Chain;
use dh_model::random::SplitMix;
use dh_model::{JointKind, JointLimits, Robot};
use nalgebra::DMatrix;

/// Limits assumed where the robot file gives none (documented in `docs/identification.md`):
/// revolute +-90 degrees about zero, 1 rad/s, 3 rad/s^2; prismatic +-0.1 m, 0.2 m/s, 0.5 m/s^2.
pub fn limits_or_defaults(kind: JointKind, limits: &JointLimits) -> (f64, f64, f64, f64) {
    let (range, velocity, acceleration) = match kind {
        JointKind::Revolute => (std::f64::consts::FRAC_PI_2, 1.0, 3.0),
        JointKind::Prismatic => (0.1, 0.2, 0.5),
    };
    let (low, high) = limits.position.unwrap_or((-range, range));
    (
        low,
        high,
        limits.velocity.unwrap_or(velocity),
        limits.acceleration.unwrap_or(acceleration),
    )
}

/// What the search optimises. Both figures are reported either way ([`Design`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Criterion {
    /// Minimise the condition number of the stacked base regressor, columns scaled to unit
    /// norm: every base parameter excited about as well as the others.
    #[default]
    ConditionNumber,
    /// Maximise the log-determinant of the base parameters' information matrix: the smallest
    /// confidence ellipsoid, so standard deviations small overall. It credits information
    /// gained in every direction, where the condition number sees only the weakest one (past
    /// about 1e8, at rounding level, its gradients are numerically useless).
    DOptimal,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExcitationConfig {
    /// Period of the series, s.
    pub period: f64,
    pub harmonics: usize,
    /// Candidate trajectories tried (random, then refined).
    pub candidates: usize,
    /// States per period at which the regressor is stacked.
    pub states: usize,
    pub seed: u64,
    pub criterion: Criterion,
}

impl Default for ExcitationConfig {
    fn default() -> Self {
        ExcitationConfig {
            period: 10.0,
            harmonics: 5,
            candidates: 400,
            states: 200,
            seed: 1,
            criterion: Criterion::ConditionNumber,
        }
    }
}

/// A periodic trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Excitation {
    pub period: f64,
    pub centre: Vec<f64>,
    /// Per joint, per harmonic l = 1.. : the sine and cosine amplitudes.
    pub sine: Vec<Vec<f64>>,
    pub cosine: Vec<Vec<f64>>,
}

impl Excitation {
    /// q, qd, qdd at time t.
    pub fn state(&self, t: f64) -> [Vec<f64>; 3] {
        let w = 2.0 * std::f64::consts::PI / self.period;
        let n = self.centre.len();
        let mut q = self.centre.clone();
        let mut qd = vec![0.0; n];
        let mut qdd = vec![0.0; n];
        for j in 0..n {
            for (l, (a, b)) in self.sine[j].iter().zip(&self.cosine[j]).enumerate() {
                let lw = (l + 1) as f64 * w;
                let (s, c) = (lw * t).sin_cos();
                q[j] += a * s + b * c;
                qd[j] += lw * (a * c - b * s);
                qdd[j] -= lw * lw * (a * s + b * c);
            }
        }
        [q, qd, qdd]
    }
}

/// The trajectory found, and how good it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    pub excitation: Excitation,
    /// Condition number of the base regressor stacked over one period, columns scaled to unit
    /// norm (minimised by [`Criterion::ConditionNumber`]).
    pub condition_number: f64,
    /// ln det(M) / P, M the information matrix of the P base parameters per state (W_B^T W_B
    /// averaged over the period's states), unscaled (SI units: a fixed scale would shift
    /// every design's figure alike): the log of M's geometric mean eigenvalue, maximised by
    /// [`Criterion::DOptimal`]; -inf if M is singular. One more than another design's shrinks
    /// the geometric mean of the standard deviations along the confidence ellipsoid's axes
    /// by a factor e^(-1/2).
    pub log_det_per_parameter: f64,
    /// Both figures of the best random candidate (by the criterion optimised) before
    /// refinement, for the report.
    pub first_condition_number: f64,
    pub first_log_det_per_parameter: f64,
    /// The limits used per joint: low, high, velocity, acceleration (SI).
    pub limits: Vec<(f64, f64, f64, f64)>,
    pub base_parameters: usize,
}

/// The series scaled, joint by joint, to the largest amplitude within the limits (with 2 %
/// to spare), centred in the position range.
fn within_limits(
    sine: &[Vec<f64>],
    cosine: &[Vec<f64>],
    period: f64,
    limits: &[(f64, f64, f64, f64)],
) -> Excitation {
    let n = limits.len();
    let raw = Excitation {
        period,
        centre: vec![0.0; n],
        sine: sine.to_vec(),
        cosine: cosine.to_vec(),
    };
    let mut peaks = vec![[0.0f64; 3]; n];
    let checks = 2000;
    for k in 0..checks {
        let [q, qd, qdd] = raw.state(period * k as f64 / checks as f64);
        for j in 0..n {
            peaks[j][0] = peaks[j][0].max(q[j].abs());
            peaks[j][1] = peaks[j][1].max(qd[j].abs());
            peaks[j][2] = peaks[j][2].max(qdd[j].abs());
        }
    }
    let mut scaled = raw.clone();
    for j in 0..n {
        let (low, high, velocity, acceleration) = limits[j];
        let scale = 0.98
            * [
                0.5 * (high - low) / peaks[j][0],
                velocity / peaks[j][1],
                acceleration / peaks[j][2],
            ]
            .into_iter()
            .filter(|s| s.is_finite())
            .fold(f64::INFINITY, f64::min);
        let scale = if scale.is_finite() { scale } else { 0.0 };
        scaled.centre[j] = 0.5 * (low + high);
        for v in scaled.sine[j].iter_mut().chain(scaled.cosine[j].iter_mut()) {
            *v *= scale;
        }
    }
    scaled
}

/// W_B^T W_B summed over `states` states evenly spread over one period: the information
/// matrix of the base parameters (per unit noise variance).
fn information(
    chain: &Chain,
    kept: &[usize],
    excitation: &Excitation,
    states: usize,
) -> DMatrix<f64> {
    let mut information = DMatrix::<f64>::zeros(kept.len(), kept.len());
    let regressors = full_regressors(chain, states, |k| {
        excitation.state(excitation.period * k as f64 / states as f64)
    });
    for w in &regressors {
        let w_b = DMatrix::from_fn(6, kept.len(), |r, c| w[(r, kept[c])]);
        information += w_b.transpose() * &w_b;
    }
    information
}

/// How well a trajectory excites the base parameters, from one stacking of the information.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Figures {
    condition_number: f64,
    /// The log-determinant is taken of the unscaled information per state, not of the
    /// column-scaled matrix the condition number uses: scaling by the candidate's own column
    /// norms would make it one more conditioning figure (every diagonal 1), blind to how much
    /// a trajectory excites. Any fixed scaling (units, the file's magnitudes) would shift
    /// every candidate's figure by the same constant and leave the search unchanged, so none
    /// is applied; dividing by the states and by P keeps the figure independent of the
    /// sampling and comparable across robots with different P.
    log_det_per_parameter: f64,
}

impl Figures {
    /// `information` summed over `states` states.
    fn of(information: &DMatrix<f64>, states: usize) -> Figures {
        let p = information.nrows();
        let scale: Vec<f64> = (0..p)
            .map(|k| information[(k, k)].sqrt().max(1e-300))
            .collect();
        let scaled = DMatrix::from_fn(p, p, |r, c| information[(r, c)] / (scale[r] * scale[c]));
        let eigen = scaled.symmetric_eigenvalues();
        let smallest = eigen.min();
        // A parameter never excited has a zero column, and its scaled diagonal is 0/0.
        let condition_number = if smallest <= 0.0 || eigen.iter().any(|l| l.is_nan()) {
            f64::INFINITY
        } else {
            (eigen.max() / smallest).sqrt()
        };
        // det(M) = det(D S D), D the column norms and S the scaled matrix: S has a unit
        // diagonal, while M's entries, for parameters in kg, kg m and kg m^2, span decades.
        let scaled_log_det = log_det(scaled);
        let log_det_per_parameter = if scaled_log_det == f64::NEG_INFINITY {
            f64::NEG_INFINITY
        } else {
            let log_scale: f64 = scale.iter().map(|s| 2.0 * s.ln()).sum();
            (scaled_log_det + log_scale) / p as f64 - (states as f64).ln()
        };
        Figures {
            condition_number,
            log_det_per_parameter,
        }
    }

    /// What the search minimises.
    fn cost(&self, criterion: Criterion) -> f64 {
        match criterion {
            Criterion::ConditionNumber => self.condition_number,
            Criterion::DOptimal => -self.log_det_per_parameter,
        }
    }
}

/// ln det of a symmetric matrix by Cholesky, 2 sum ln L_ii; -inf (the worst information) if
/// it is not positive definite, never NaN.
fn log_det(symmetric: DMatrix<f64>) -> f64 {
    let Some(cholesky) = symmetric.cholesky() else {
        return f64::NEG_INFINITY;
    };
    let diagonal = cholesky.l_dirty().diagonal();
    if diagonal.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
        return f64::NEG_INFINITY;
    }
    diagonal.iter().map(|d| 2.0 * d.ln()).sum()
}

/// An excitation for `robot` within its joints' limits; `progress` is told each candidate.
pub fn design(
    robot: &Robot,
    config: &ExcitationConfig,
    mut progress: impl FnMut(usize),
) -> Result<Design, String> {
    if !(config.period.is_finite() && config.period > 0.0) {
        return Err(format!("the period must be > 0 s, found {}", config.period));
    }
    if config.harmonics == 0 || config.candidates == 0 || config.states == 0 {
        return Err("harmonics, candidates and states must each be at least 1".into());
    }
    let chain = Chain::without_regrouping(robot);
    let kept = base_parameters(robot).kept();
    let limits: Vec<_> = robot
        .joints
        .iter()
        .map(|j| limits_or_defaults(j.kind, &j.limits))
        .collect();
    let n = robot.dof();
    let h = config.harmonics;
    let mut random = SplitMix(config.seed ^ 0x0e5c_17a7_1011);
    // Amplitudes fall with the harmonic, as position amplitudes of a smooth motion do.
    let mut draw = |spread: f64, around: Option<&[Vec<Vec<f64>>; 2]>| -> [Vec<Vec<f64>>; 2] {
        std::array::from_fn(|part| {
            (0..n)
                .map(|j| {
                    (0..h)
                        .map(|l| {
                            let base = around.map_or(0.0, |a| a[part][j][l]);
                            base + spread * random.uniform(-1.0, 1.0) / (l + 1) as f64
                        })
                        .collect()
                })
                .collect()
        })
    };
    let evaluate = |coefficients: &[Vec<Vec<f64>>; 2]| {
        let excitation = within_limits(&coefficients[0], &coefficients[1], config.period, &limits);
        let stacked = information(&chain, &kept, &excitation, config.states);
        (excitation, Figures::of(&stacked, config.states))
    };
    let cost = |figures: &Figures| figures.cost(config.criterion);
    let random_tries = (config.candidates / 2).max(1);
    let mut best = draw(1.0, None);
    let (mut best_excitation, mut best_figures) = evaluate(&best);
    progress(1);
    for k in 1..random_tries {
        let candidate = draw(1.0, None);
        let (excitation, figures) = evaluate(&candidate);
        if cost(&figures) < cost(&best_figures) {
            (best, best_excitation, best_figures) = (candidate, excitation, figures);
        }
        progress(k + 1);
    }
    let first_figures = best_figures;
    // (1+1)-ES: a step that improves is kept and the spread grows; otherwise it shrinks.
    let mut spread = 0.3;
    for k in random_tries..config.candidates {
        let candidate = draw(spread, Some(&best));
        let (excitation, figures) = evaluate(&candidate);
        if cost(&figures) < cost(&best_figures) {
            (best, best_excitation, best_figures) = (candidate, excitation, figures);
            spread *= 1.5;
        } else {
            spread *= 0.9;
        }
        spread = spread.clamp(1e-3, 1.0);
        progress(k + 1);
    }
    Ok(Design {
        excitation: best_excitation,
        condition_number: best_figures.condition_number,
        log_det_per_parameter: best_figures.log_det_per_parameter,
        first_condition_number: first_figures.condition_number,
        first_log_det_per_parameter: first_figures.log_det_per_parameter,
        limits,
        base_parameters: kept.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use dh_model::parse_robot;

    fn kuka() -> Robot {
        let path = format!("{}/../robots/kuka_kr1000.yaml", env!("CARGO_MANIFEST_DIR"));
        parse_robot("k.yaml", &std::fs::read_to_string(path).unwrap()).unwrap()
    }

    #[test]
    fn log_det_of_known_matrices_and_of_singular_ones() {
        let diagonal =
            DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 2.0, 3.0, 4.0]));
        assert!((log_det(diagonal) - 24f64.ln()).abs() < 1e-15);
        // det [[4, 2], [2, 3]] = 8.
        let full = DMatrix::from_row_slice(2, 2, &[4.0, 2.0, 2.0, 3.0]);
        assert!((log_det(full) - 8f64.ln()).abs() < 1e-15);
        // Singular, indefinite, zero, not a number: the worst, never NaN.
        for entries in [
            [1.0, 2.0, 2.0, 4.0],
            [1.0, 2.0, 2.0, 1.0],
            [0.0; 4],
            [f64::NAN, 0.0, 0.0, 1.0],
        ] {
            let m = DMatrix::from_row_slice(2, 2, &entries);
            assert_eq!(log_det(m), f64::NEG_INFINITY, "{entries:?}");
        }
        // diag(1, 4) summed over 2 states: M = diag(1/2, 2), det 1, so ln det / P = 0; its
        // scaled matrix is the identity, condition number 1.
        let information = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 4.0]));
        let figures = Figures::of(&information, 2);
        assert_eq!(figures.condition_number, 1.0);
        assert!(figures.log_det_per_parameter.abs() < 1e-15);
        // A parameter never excited: both figures at their worst.
        let blind = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 0.0]));
        let figures = Figures::of(&blind, 2);
        assert_eq!(figures.condition_number, f64::INFINITY);
        assert_eq!(figures.log_det_per_parameter, f64::NEG_INFINITY);
    }

    #[test]
    fn the_d_optimal_design_carries_more_information_within_the_limits() {
        let robot = kuka();
        let config = |criterion| ExcitationConfig {
            candidates: 12,
            states: 60,
            criterion,
            ..ExcitationConfig::default()
        };
        let by_condition = design(&robot, &config(Criterion::ConditionNumber), |_| {}).unwrap();
        let d_optimal = design(&robot, &config(Criterion::DOptimal), |_| {}).unwrap();
        // By construction: refinement only keeps improvements, and both searches draw the
        // same random candidates, of which the d-optimal one keeps the most informative.
        assert!(d_optimal.log_det_per_parameter >= d_optimal.first_log_det_per_parameter);
        assert!(d_optimal.first_log_det_per_parameter >= by_condition.first_log_det_per_parameter);
        assert!(d_optimal.log_det_per_parameter.is_finite());
        // Measured (this seed): 0.157 against -0.610 for the condition number's design.
        assert!(d_optimal.log_det_per_parameter > by_condition.log_det_per_parameter + 0.5);
        // The figure against the eigenvalues of the same stacked information per state, its
        // unscaled matrix (eigenvalues from 1e-2 to 6e2 here).
        let chain = Chain::without_regrouping(&robot);
        let kept = base_parameters(&robot).kept();
        let stacked = information(&chain, &kept, &d_optimal.excitation, 60) / 60.0;
        let eigen = stacked.symmetric_eigenvalues();
        let from_eigen = eigen.iter().map(|l| l.ln()).sum::<f64>() / kept.len() as f64;
        let relative = (from_eigen - d_optimal.log_det_per_parameter).abs() / from_eigen.abs();
        assert!(
            relative < 1e-9,
            "{from_eigen} {}",
            d_optimal.log_det_per_parameter
        );
        let e = &d_optimal.excitation;
        for k in 0..500 {
            let [q, qd, qdd] = e.state(0.02 * k as f64);
            for (j, &(low, high, v, a)) in d_optimal.limits.iter().enumerate() {
                assert!(q[j] >= low && q[j] <= high && qd[j].abs() <= v && qdd[j].abs() <= a);
            }
        }
    }

    #[test]
    fn the_trajectory_keeps_to_the_limits_and_its_derivatives_are_exact() {
        let mut robot = kuka();
        robot.joints[1].limits = JointLimits {
            position: Some((-1.0, 0.2)),
            velocity: Some(0.5),
            acceleration: Some(1.0),
        };
        let config = ExcitationConfig {
            candidates: 12,
            states: 60,
            ..ExcitationConfig::default()
        };
        let design = design(&robot, &config, |_| {}).unwrap();
        assert!(design.condition_number.is_finite());
        assert!(design.condition_number <= design.first_condition_number);
        let e = &design.excitation;
        let dt = 1e-5;
        for k in 0..500 {
            let t = 0.02 * k as f64;
            let [q, qd, qdd] = e.state(t);
            for (j, &(low, high, v, a)) in design.limits.iter().enumerate() {
                assert!(q[j] >= low && q[j] <= high, "joint {j} at {t}: {}", q[j]);
                assert!(qd[j].abs() <= v && qdd[j].abs() <= a);
            }
            // Central differences of q and qd give qd and qdd.
            let ([q0, qd0, _], [q1, qd1, _]) = (e.state(t - dt), e.state(t + dt));
            for j in 0..6 {
                assert!(((q1[j] - q0[j]) / (2.0 * dt) - qd[j]).abs() < 1e-6);
                assert!(((qd1[j] - qd0[j]) / (2.0 * dt) - qdd[j]).abs() < 1e-5);
            }
        }
        // Joint 2's range is [-1, 0.2]: the trajectory is centred in it.
        assert!((e.centre[1] + 0.4).abs() < 1e-12);
        // Periodic.
        let ([a, ..], [b, ..]) = (e.state(0.3), e.state(0.3 + e.period));
        assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-9));
    }
}
