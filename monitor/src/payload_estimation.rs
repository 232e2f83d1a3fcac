//! Estimating what the robot carries from contact-free samples of the base wrench: least
//! squares on the payload regressor (the base wrench is linear in the payload's ten
//! parameters), accumulated sample by sample in fixed-size normal equations, so that an update
//! allocates nothing and costs the same at the first sample and the millionth.
//!
//! Static poses make the payload's mass and the components of its first moment across gravity
//! observable (several flange orientations give all three); motion adds the inertia. What the
//! samples do not show stays at the prior (weakly held), with a large uncertainty. The estimate
//! is physically possible by construction: when the least-squares solution is not, the
//! estimator solves the constrained problem (pseudo-inertia positive semi-definite).

use crate::{Payload, PayloadError, Wrench};
use core::fmt;
use dh_core::inertia::PARAMETERS;
use dh_core::math::sqrt;
use dh_core::pseudo_inertia::{
    clamp, coordinates, matrix_of, parameters_of, physically_possible, project, pseudo_inertia,
};
use dh_core::{Implausible, PayloadRegressor, RobotDynamics, SAMPLE_LIMITS};
use nalgebra::{SMatrix, SVector};

/// The largest magnitude a payload regressor's entry may have: what a state within
/// [`SAMPLE_LIMITS`] gives at 100 m from the base (qd^2 r = 1e10), a hundred times over.
/// Larger entries are refused before they reach the sums, which squares them.
pub const MAX_REGRESSOR_ENTRY: f64 = 1e12;

type Square = SMatrix<f64, PARAMETERS, PARAMETERS>;
type Vector = SVector<f64, PARAMETERS>;

/// How the estimator weighs samples and how far the payload may be from its prior.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorConfig {
    /// Noise of one force sample, N (one standard deviation, each axis).
    pub force_noise: f64,
    /// Noise of one moment sample, N*m.
    pub moment_noise: f64,
    /// The largest payload expected, kg: the prior's spread (mass within about this much of
    /// the prior, first moments within `max_mass * max_offset`, inertias within
    /// `max_mass * max_offset^2`). It only matters for what the samples do not show.
    pub max_mass: f64,
    /// The largest offset of the payload's centre of mass from {N}, m.
    pub max_offset: f64,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        EstimatorConfig::KR1000
    }
}

impl EstimatorConfig {
    /// The sensor model of the project's evaluation (5 N, 5 N*m) and a KR 1000's range: up to
    /// 1000 kg, 0.5 m from the flange.
    pub const KR1000: EstimatorConfig = EstimatorConfig {
        force_noise: 5.0,
        moment_noise: 5.0,
        max_mass: 1000.0,
        max_offset: 0.5,
    };
}

/// Why the estimator refused a configuration or a sample, or could not give an estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EstimatorError {
    /// A configuration value is not finite and positive: which.
    Config(&'static str),
    /// A sample holds a NaN or an infinity (`regressor`, `wrench`, `joint state`); it changed
    /// nothing.
    NonFinite(&'static str),
    /// A sample holds a value beyond its plausibility limit ([`SAMPLE_LIMITS`], and
    /// [`MAX_REGRESSOR_ENTRY`] for a regressor given directly); it changed nothing.
    Implausible(Implausible),
    /// The sample would make the accumulated sums overflow (with noise settings far below any
    /// sensor's); it changed nothing.
    Overflow,
    /// No sample has been taken since the estimator was made or reset: there is nothing to
    /// estimate from.
    NoSamples,
    /// The estimate is not a payload (only if the accumulated sums overflowed).
    Payload(PayloadError),
    /// The accumulated normal equations cannot be solved (they overflowed).
    Unsolvable,
}

impl fmt::Display for EstimatorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EstimatorError::Config(what) => {
                write!(
                    f,
                    "estimator configuration: {what} must be finite and positive"
                )
            }
            EstimatorError::NonFinite(what) => {
                write!(f, "payload sample refused: its {what} is not finite")
            }
            EstimatorError::Implausible(why) => write!(f, "payload sample refused: {why}"),
            EstimatorError::Overflow => {
                f.write_str("payload sample refused: it would make the accumulated sums overflow")
            }
            EstimatorError::NoSamples => {
                f.write_str("payload estimate: no sample taken since the estimator was reset")
            }
            EstimatorError::Payload(e) => write!(f, "payload estimate: {e}"),
            EstimatorError::Unsolvable => f.write_str(
                "payload estimate: the accumulated samples overflowed; reset the estimator",
            ),
        }
    }
}

impl core::error::Error for EstimatorError {}

/// A payload estimate with its uncertainty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PayloadEstimate {
    /// Physically possible.
    pub payload: Payload,
    /// One standard deviation of each of the ten parameters (the layout of
    /// [`Payload::parameters`]), from the information the samples and the prior hold, scaled by
    /// the residuals' own spread when that is larger than the configured noise.
    pub standard_deviation: [f64; PARAMETERS],
    /// One standard deviation of the centre of mass, m, each axis of {N} (first order).
    pub com_standard_deviation: [f64; 3],
    /// Whether the least-squares solution was not physically possible, so that the estimate
    /// lies on the boundary of what is.
    pub constrained: bool,
    /// Samples the estimate rests on.
    pub samples: u64,
    /// The parameters' covariance (the same scaling as `standard_deviation`).
    pub covariance: SMatrix<f64, PARAMETERS, PARAMETERS>,
}

impl PayloadEstimate {
    /// One standard deviation of what the estimate predicts for each wrench axis with this
    /// regressor (`sqrt(y_k C y_k^T)` for row k): how far a sample may fall from the running
    /// estimate for reasons of the estimate alone.
    pub fn prediction_deviation(&self, regressor: &PayloadRegressor) -> [f64; 6] {
        core::array::from_fn(|k| {
            let y = regressor.row(k);
            sqrt((y * self.covariance * y.transpose())[(0, 0)].max(0.0))
        })
    }
}

/// Recursive least squares for a payload's ten parameters (normal equations, no forgetting):
/// [`reset`](Self::reset) at a grasp or a release, [`observe`](Self::observe) each
/// contact-free sample, [`estimate`](Self::estimate) when the motion has shown enough.
#[derive(Clone, Debug, PartialEq)]
pub struct PayloadEstimator {
    config: EstimatorConfig,
    /// Information of the prior (diagonal) and its mean.
    prior_information: Vector,
    prior: Vector,
    /// Sum of Y^T W Y and of Y^T W r over the samples; sum of r^T W r.
    information: Square,
    projection: Vector,
    weighted_squares: f64,
    samples: u64,
}

impl PayloadEstimator {
    /// An estimator whose prior is `prior` (the payload announced, or [`Payload::NONE`]).
    pub fn new(config: EstimatorConfig, prior: &Payload) -> Result<Self, EstimatorError> {
        let checks = [
            (config.force_noise, "force_noise"),
            (config.moment_noise, "moment_noise"),
            (config.max_mass, "max_mass"),
            (config.max_offset, "max_offset"),
        ];
        for (value, what) in checks {
            if !(value.is_finite() && value > 0.0) {
                return Err(EstimatorError::Config(what));
            }
        }
        let (m, l) = (config.max_mass, config.max_offset);
        let spread = [
            m,
            m * l,
            m * l,
            m * l,
            m * l * l,
            m * l * l,
            m * l * l,
            m * l * l,
        ];
        let spread = |k: usize| spread[k.min(7)];
        let mut estimator = PayloadEstimator {
            config,
            prior_information: Vector::from_fn(|k, _| 1.0 / (spread(k) * spread(k))),
            prior: Vector::zeros(),
            information: Square::zeros(),
            projection: Vector::zeros(),
            weighted_squares: 0.0,
            samples: 0,
        };
        estimator.reset(prior);
        Ok(estimator)
    }

    /// Forgets every sample and starts again from `prior`: at a grasp or a release.
    pub fn reset(&mut self, prior: &Payload) {
        self.prior = Vector::from(prior.parameters());
        self.information = Square::zeros();
        self.projection = Vector::zeros();
        self.weighted_squares = 0.0;
        self.samples = 0;
    }

    pub fn config(&self) -> &EstimatorConfig {
        &self.config
    }

    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// One contact-free sample: the payload regressor at the robot's state and the part of the
    /// (bias-free) sensor reading that the robot without payload does not explain.
    pub fn add_sample(
        &mut self,
        regressor: &PayloadRegressor,
        residual: &Wrench,
    ) -> Result<(), EstimatorError> {
        if regressor.iter().any(|v| !v.is_finite()) {
            return Err(EstimatorError::NonFinite("regressor"));
        }
        if let Some(&value) = regressor.iter().find(|v| v.abs() > MAX_REGRESSOR_ENTRY) {
            return Err(EstimatorError::Implausible(Implausible {
                what: "regressor",
                index: 0,
                value,
                limit: MAX_REGRESSOR_ENTRY,
            }));
        }
        let r: [f64; 6] = (*residual).into();
        if r.iter().any(|v| !v.is_finite()) {
            return Err(EstimatorError::NonFinite("wrench"));
        }
        SAMPLE_LIMITS
            .check_wrench(&r)
            .map_err(EstimatorError::Implausible)?;
        let weight = |row: usize| {
            let noise = match row < 3 {
                true => self.config.force_noise,
                false => self.config.moment_noise,
            };
            1.0 / (noise * noise)
        };
        // On copies, taken only if they stay finite: a refused sample changes nothing.
        let (mut information, mut projection) = (self.information, self.projection);
        let mut weighted_squares = self.weighted_squares;
        // Y^T W Y, upper triangle then mirrored: the regressor has many zero entries.
        for (row, &reading) in r.iter().enumerate() {
            let w = weight(row);
            let y = regressor.row(row);
            for a in 0..PARAMETERS {
                let wa = w * y[a];
                if wa == 0.0 {
                    continue;
                }
                projection[a] += wa * reading;
                for b in a..PARAMETERS {
                    information[(a, b)] += wa * y[b];
                }
            }
            weighted_squares += w * reading * reading;
        }
        for a in 0..PARAMETERS {
            for b in 0..a {
                information[(a, b)] = information[(b, a)];
            }
        }
        let finite = information
            .iter()
            .chain(projection.iter())
            .all(|v| v.is_finite());
        if !(finite && weighted_squares.is_finite()) {
            return Err(EstimatorError::Overflow);
        }
        (self.information, self.projection) = (information, projection);
        self.weighted_squares = weighted_squares;
        self.samples += 1;
        Ok(())
    }

    /// One contact-free sample from the robot's state and the bias-free sensor reading in {S}:
    /// the residual is `wrench - robot.base_wrench(q, qd, qdd)`.
    pub fn observe<R: RobotDynamics<N>, const N: usize>(
        &mut self,
        robot: &R,
        q: &[f64; N],
        qd: &[f64; N],
        qdd: &[f64; N],
        wrench: &Wrench,
    ) -> Result<(), EstimatorError> {
        if q.iter().chain(qd).chain(qdd).any(|v| !v.is_finite()) {
            return Err(EstimatorError::NonFinite("joint state"));
        }
        SAMPLE_LIMITS
            .check_state(q, qd, qdd)
            .map_err(EstimatorError::Implausible)?;
        let residual = *wrench - robot.base_wrench(q, qd, qdd);
        self.add_sample(&robot.payload_regressor(q, qd, qdd), &residual)
    }

    /// The estimate from the samples so far and the prior.
    pub fn estimate(&self) -> Result<PayloadEstimate, EstimatorError> {
        if self.samples == 0 {
            return Err(EstimatorError::NoSamples);
        }
        let prior_information = Square::from_diagonal(&self.prior_information);
        let information = self.information + prior_information;
        let right = self.projection + prior_information * self.prior;
        // Positive definite, since the prior's information is; but after very many samples
        // of a few states the prior drowns in the sums' rounding (about 1e-16 of the largest
        // information per sample). Then the smallest floor relative to the largest
        // information that makes it definite again stands in for the prior.
        let largest = (0..PARAMETERS).fold(0.0f64, |m, k| m.max(information[(k, k)]));
        let cholesky = [0.0, 1e-12, 1e-9, 1e-6]
            .iter()
            .find_map(|floor| (information + Square::identity() * (floor * largest)).cholesky())
            .ok_or(EstimatorError::Unsolvable)?;
        let solution = cholesky.solve(&right);
        let (parameters, constrained) = match physically_possible(&solution) {
            true => (solution, false),
            false => (constrained_solution(&information, &solution), true),
        };
        let payload = Payload::from_parameters(&parameters.into())
            .or_else(|_| Payload::from_parameters(&project(&parameters).into()))
            .map_err(EstimatorError::Payload)?;
        // A posteriori variance factor: the residuals' spread against the configured noise.
        let data_dof = 6 * self.samples;
        let variance_factor = if data_dof > PARAMETERS as u64 {
            let fitted = self.weighted_squares - 2.0 * solution.dot(&self.projection)
                + solution.dot(&(self.information * solution));
            (fitted.max(0.0) / (data_dof - PARAMETERS as u64) as f64).max(1.0)
        } else {
            1.0
        };
        let covariance = cholesky.inverse() * variance_factor;
        let standard_deviation = core::array::from_fn(|k| sqrt(covariance[(k, k)].max(0.0)));
        // c = h / m: dc_k = dh_k / m - h_k dm / m^2.
        let m = payload.mass();
        let com = payload.com();
        let com_standard_deviation = core::array::from_fn(|k| {
            if m <= 0.0 {
                return f64::INFINITY;
            }
            let (gm, gh) = (-com[k] / m, 1.0 / m);
            let variance = gm * gm * covariance[(0, 0)]
                + 2.0 * gm * gh * covariance[(0, k + 1)]
                + gh * gh * covariance[(k + 1, k + 1)];
            sqrt(variance.max(0.0))
        });
        Ok(PayloadEstimate {
            payload,
            standard_deviation,
            com_standard_deviation,
            constrained,
            samples: self.samples,
            covariance,
        })
    }
}

/// At most this many accelerated projected-gradient steps in the constrained solve.
const CONSTRAINED_STEPS: usize = 200;

/// Minimises (p - s)^T A (p - s) over physically possible parameters p: accelerated projected
/// gradient (FISTA) in the pseudo-inertia's orthonormal coordinates, where the constraint is the
/// positive semi-definite cone and projection is an eigenvalue clamp. Convex, so it converges
/// to the constrained optimum; bounded, so its cost is too.
fn constrained_solution(information: &Square, solution: &Vector) -> Vector {
    // T: coordinates -> parameters (linear), and the objective's Hessian T^T A T.
    let columns: [Vector; PARAMETERS] = core::array::from_fn(|k| {
        let mut unit = Vector::zeros();
        unit[k] = 1.0;
        parameters_of(&matrix_of(&unit))
    });
    let t = Square::from_columns(&columns);
    let hessian = t.transpose() * information * t;
    // The largest eigenvalue by power iteration, a little over: the step is 1/L.
    let mut v = Vector::from_element(1.0);
    let mut largest = 0.0;
    for _ in 0..50 {
        let next = hessian * v;
        let norm = next.norm();
        if norm.is_nan() || norm <= 0.0 {
            break;
        }
        largest = norm / v.norm();
        v = next / norm;
    }
    let lipschitz = 1.05 * largest;
    if lipschitz.is_nan() || lipschitz <= 0.0 || lipschitz.is_infinite() {
        return project(solution);
    }
    let gradient = |x: &Vector| t.transpose() * (information * (t * x - solution));
    let feasible = |x: &Vector| coordinates(&clamp(&matrix_of(x)));
    let mut x = coordinates(&clamp(&pseudo_inertia(solution)));
    let mut y = x;
    let mut step = 1.0f64;
    for _ in 0..CONSTRAINED_STEPS {
        let next = feasible(&(y - gradient(&y) / lipschitz));
        let next_step = 0.5 * (1.0 + sqrt(1.0 + 4.0 * step * step));
        y = next + (next - x) * ((step - 1.0) / next_step);
        let moved = (next - x).norm();
        x = next;
        step = next_step;
        if moved <= 1e-13 * x.norm() {
            break;
        }
    }
    t * x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pseudo_inertia_round_trips_and_tells_possible_from_impossible() {
        let box_payload =
            Payload::new(50.0, [0.1, -0.2, 0.3], [2.0, 3.0, 4.0, 0.1, 0.2, -0.1]).unwrap();
        let p = Vector::from(box_payload.parameters());
        assert!((parameters_of(&pseudo_inertia(&p)) - p).norm() < 1e-12);
        assert!((matrix_of(&coordinates(&pseudo_inertia(&p))) - pseudo_inertia(&p)).norm() < 1e-12);
        assert!(physically_possible(&p));
        // A rod thinner than possible: J about the COM breaks the triangle inequality.
        let impossible = Payload::new(1.0, [0.0; 3], [0.0; 6]).unwrap().parameters();
        let mut impossible = Vector::from(impossible);
        impossible[9] = 1.0; // Jzz alone
        assert!(!physically_possible(&impossible));
        let projected = project(&impossible);
        assert!(physically_possible(&projected));
        assert!(Payload::from_parameters(&projected.into()).is_ok());
    }
}
