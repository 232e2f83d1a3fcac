//! Replaying recorded rows through the base monitor under the measurement model of
//! [`crate::measurement`], written once for every study: the tare at rest, one sample
//! (the sensor and encoders read the row, the monitor is handed what they read), and the
//! contact-free cycles back to back.

use crate::data::Row;
use crate::measurement::Measurement;
use crate::N;
use dh_dynamics::{CollisionMonitor, MonitorConfig, RobotDynamics, Status, Wrench};

/// The rows are 1 ms apart.
pub const SAMPLE_PERIOD: f64 = 1e-3;

/// The seed of noise draw `repeat` of trial `k`: distinct for every pair, spread over the bits.
pub fn trial_seed(seed: u64, k: usize, repeats: usize, repeat: usize) -> u64 {
    seed ^ ((k * repeats + repeat) as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
}

/// A monitor of `robot` tared on the `rest` rows as `sensor` reads them (at the tare's time,
/// so without drift).
pub fn tared<R: RobotDynamics<N>>(
    robot: R,
    config: MonitorConfig,
    rest: &[Row],
    sensor: &mut Measurement,
) -> CollisionMonitor<R, N> {
    let mut monitor = CollisionMonitor::new(robot, config).expect("valid settings");
    let samples: Vec<(Wrench, [f64; N])> = rest
        .iter()
        .map(|r| (sensor.sensor(&r.wrench, 0.0), Measurement::encoder(&r.q)))
        .collect();
    monitor
        .tare(samples.iter().map(|(w, q)| (w, q)))
        .expect("finite rest samples");
    monitor
}

/// One sample at time `t` (since the tare): the sensor and the encoders read `row`, and the
/// monitor gets their readings with the controller's velocity and acceleration. `None` where
/// the monitor refused the sample.
pub fn feed<R: RobotDynamics<N>>(
    monitor: &mut CollisionMonitor<R, N>,
    sensor: &mut Measurement,
    row: &Row,
    t: f64,
) -> Option<Status> {
    let raw = sensor.sensor(&row.wrench, t);
    let q = Measurement::encoder(&row.q);
    monitor.update(t, &raw, &q, &row.qd, &row.qdd).ok()
}

/// A row of a contact-free run and its time in the run.
pub struct TimedRow<'a> {
    pub t: f64,
    pub row: &'a Row,
    /// Whether the row is its cycle's first: the recorded cycles are not continuous with
    /// each other.
    pub starts_cycle: bool,
}

/// Replays the contact-free `cycles` back to back, [`SAMPLE_PERIOD`] apart, until `seconds`
/// have passed at the end of a cycle (the physics of a cycle repeats; the measurement goes
/// on). Hands `sample` every row; returns the run's length.
pub fn back_to_back<'a>(
    cycles: &'a [Vec<Row>],
    seconds: f64,
    mut sample: impl FnMut(TimedRow<'a>),
) -> f64 {
    let mut t = 0.0;
    loop {
        for cycle in cycles {
            for (k, row) in cycle.iter().enumerate() {
                t += SAMPLE_PERIOD;
                sample(TimedRow {
                    t,
                    row,
                    starts_cycle: k == 0,
                });
            }
            if t >= seconds {
                return t;
            }
        }
    }
}
