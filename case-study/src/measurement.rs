//! What the controller measures, applied here from a seed to the simulation's clean signals:
//!
//! - sensor: white noise sigma = 5 N and 5 N*m per axis, a 16-bit converter over +-65 kN and
//!   +-100 kN*m (2 N and 3 N*m steps), an offset of up to 50 N / 20 N*m taken out by a tare at
//!   rest, then a linear drift of up to 0.1 N/min and 0.1 N*m/min per axis;
//! - encoders: positions quantised to 2^-20 turn;
//! - drives (the fused runs, [`DriveMeasurement`]): torque with white noise of 0.5 % of the
//!   joint's peak torque per sample, then a 16-bit converter over twice the peak each way;
//!   joint velocity from the motor encoder (2^20 counts per motor turn behind a gear of
//!   [`GEAR_RATIO`]) by the second-order backward difference;
//! - velocities and accelerations: in the collision runs, what the controller commands (its
//!   velocity now and the acceleration of the torque it holds for the next step); estimating
//!   accelerations from quantised positions at 1 kHz would be far noisier. [`estimate`] is
//!   that estimate, from exact positions, for the article's Table 2.

use crate::N;
use dh_dynamics::Wrench;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A standard normal draw (Box-Muller).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The sensor and encoders of one run.
pub struct Measurement {
    rng: ChaCha8Rng,
    offset: [f64; 6],
    drift_per_s: [f64; 6],
}

impl Measurement {
    /// The converter's step per axis.
    pub const STEP: [f64; 6] = [2.0, 2.0, 2.0, 3.0, 3.0, 3.0];
    /// The sensor's white noise per axis.
    pub const SIGMA: [f64; 6] = [5.0; 6];
    /// The encoders' resolution, rad.
    pub const ENCODER_STEP: f64 = std::f64::consts::TAU / 1_048_576.0;

    /// A run's sensor, its offset and drift drawn from `seed`.
    pub fn new(seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let offset =
            std::array::from_fn(|k| rng.random_range(-1.0..1.0) * if k < 3 { 50.0 } else { 20.0 });
        let drift_per_s = std::array::from_fn(|_| rng.random_range(-1.0..1.0) * 0.1 / 60.0);
        Measurement {
            rng,
            offset,
            drift_per_s,
        }
    }

    /// What the sensor reads at `since_tare` seconds after the tare.
    pub fn sensor(&mut self, clean: &Wrench, since_tare: f64) -> Wrench {
        let clean = clean.to_array();
        Wrench::from_array(std::array::from_fn(|k| {
            let v = clean[k]
                + self.offset[k]
                + self.drift_per_s[k] * since_tare
                + Self::SIGMA[k] * gaussian(&mut self.rng);
            (v / Self::STEP[k]).round() * Self::STEP[k]
        }))
    }

    /// What the encoders read.
    pub fn encoder(q: &[f64; N]) -> [f64; N] {
        q.map(|x| (x / Self::ENCODER_STEP).round() * Self::ENCODER_STEP)
    }
}

/// The drives' gear ratio assumed for every joint (motor turns per joint turn).
pub const GEAR_RATIO: f64 = 150.0;
/// The drive torque's noise, as a fraction of each joint's peak torque.
pub const TORQUE_NOISE: f64 = 0.005;

/// The drives of one run: torque noise and quantisation, motor-encoder velocities.
pub struct DriveMeasurement {
    rng: ChaCha8Rng,
    sigma: [f64; N],
    step: [f64; N],
    /// The last two quantised positions, for the backward difference.
    history: Option<([f64; N], Option<[f64; N]>)>,
}

impl DriveMeasurement {
    pub fn new(seed: u64, peak: &[f64; N]) -> Self {
        DriveMeasurement {
            rng: ChaCha8Rng::seed_from_u64(seed),
            sigma: peak.map(|p| TORQUE_NOISE * p),
            step: peak.map(|p| 4.0 * p / 65536.0),
            history: None,
        }
    }

    /// The torque the drives report.
    pub fn torque(&mut self, tau: &[f64; N]) -> [f64; N] {
        std::array::from_fn(|i| {
            let v = tau[i] + self.sigma[i] * gaussian(&mut self.rng);
            (v / self.step[i]).round() * self.step[i]
        })
    }

    /// The joint position the motor encoder gives (behind the gear, [`GEAR_RATIO`]).
    pub fn position(q: &[f64; N]) -> [f64; N] {
        let step = Self::MOTOR_STEP;
        q.map(|x| (x / step).round() * step)
    }

    /// The motor encoder's step in joint angle, rad: 2^20 counts per motor turn.
    pub const MOTOR_STEP: f64 = std::f64::consts::TAU / 1_048_576.0 / GEAR_RATIO;

    /// Forgets the positions: the next recording is not continuous with the last.
    pub fn restart(&mut self) {
        self.history = None;
    }

    /// The joint velocity the drives report at this sample (position `q`, samples `dt` apart):
    /// the true one until two earlier positions are known.
    pub fn velocity(&mut self, q: &[f64; N], qd: &[f64; N], dt: f64) -> [f64; N] {
        let now = Self::position(q);
        let v = match self.history {
            Some((last, Some(before))) => {
                std::array::from_fn(|i| (3.0 * now[i] - 4.0 * last[i] + before[i]) / (2.0 * dt))
            }
            _ => *qd,
        };
        self.history = Some((now, self.history.map(|h| h.0)));
        v
    }
}

/// Velocity and acceleration at sample k from positions up to k only (causal, as a controller
/// has them): second-order backward differences, errors of order dt^2.
pub fn estimate(positions: &[[f64; N]], k: usize, dt: f64) -> Option<([f64; N], [f64; N])> {
    if k < 3 || k >= positions.len() {
        return None;
    }
    let p = |j: usize, i: usize| positions[k - j][i];
    let qd = std::array::from_fn(|i| (3.0 * p(0, i) - 4.0 * p(1, i) + p(2, i)) / (2.0 * dt));
    let qdd = std::array::from_fn(|i| {
        (2.0 * p(0, i) - 5.0 * p(1, i) + 4.0 * p(2, i) - p(3, i)) / (dt * dt)
    });
    Some((qd, qdd))
}
