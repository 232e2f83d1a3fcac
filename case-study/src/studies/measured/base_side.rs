//! The base momentum monitor as the measured study feeds it ([`super::measured`]): the real
//! sensor's period means, the motor encoders' positions and their central difference, one
//! sample behind the rows.

use crate::data::Row;
use crate::drives::BaseSide;
use crate::measurement::{DriveMeasurement, Measurement};
use crate::replay::SAMPLE_PERIOD;
use crate::N;
use dh_dynamics::{BaseMomentumConfig, BaseMomentumMonitor, ContactImpulse, RobotDynamics, Wrench};

/// Where the base monitor's positions come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Positions {
    /// The motor encoders (2^20 counts per motor turn behind the 150:1 gear).
    MotorEncoders,
    /// The simulation's own, to 1e-14 rad: what no encoder gives, for the bound.
    Exact,
}

/// The base momentum monitor on measured signals, one sample behind the rows.
pub struct MomentumBase<R> {
    pub monitor: BaseMomentumMonitor<R, N>,
    sensor: Measurement,
    /// The previous row's time, motor-encoder position and reading, and the one before's
    /// position: the central difference at the previous row needs this row's position.
    previous: Option<(f64, [f64; N], Wrench)>,
    before: Option<[f64; N]>,
    positions: Positions,
}

impl<R: RobotDynamics<N>> MomentumBase<R> {
    /// The monitor of `model` with `config`, tared on `rest` as the sensor reads it (noise
    /// from `seed`).
    pub fn new(
        model: R,
        config: BaseMomentumConfig,
        positions: Positions,
        seed: u64,
        rest: &[Row],
    ) -> Self {
        let mut sensor = Measurement::new(seed);
        let mut monitor = BaseMomentumMonitor::new(model, config).expect("valid settings");
        let samples: Vec<(Wrench, [f64; N])> = rest
            .iter()
            .map(|r| {
                (
                    sensor.sensor(&period_mean(r), 0.0),
                    DriveMeasurement::position(&r.q),
                )
            })
            .collect();
        monitor
            .tare(samples.iter().map(|(w, q)| (w, q)))
            .expect("finite rest samples");
        MomentumBase {
            monitor,
            sensor,
            previous: None,
            before: None,
            positions,
        }
    }
}

/// The controller's clock at a logged time: the datasets store times as float32 (2 us apart
/// at 16 s), the samples are [`SAMPLE_PERIOD`] apart. The momentum observer divides by the
/// step, so it takes the clock's, as a controller does.
pub(crate) fn on_the_clock(t: f64) -> f64 {
    (t / SAMPLE_PERIOD).round() * SAMPLE_PERIOD
}

pub(crate) fn period_mean(row: &Row) -> Wrench {
    row.mean_wrench
        .expect("the drives dataset has fx_mean..tz_mean")
}

impl<R: RobotDynamics<N>> BaseSide for MomentumBase<R> {
    /// The row's reading arrives with the next row (the latency): this sample completes the
    /// previous row's, whose velocity is the central difference over its neighbours.
    fn sample(&mut self, t: f64, row: &Row, q: &[f64; N], _: &[f64; N]) -> bool {
        let t = on_the_clock(t);
        let q = match self.positions {
            Positions::MotorEncoders => q,
            Positions::Exact => &row.q,
        };
        let reading = self.sensor.sensor(&period_mean(row), t);
        let raised = match (self.previous, self.before) {
            (Some((t_prev, q_prev, reading_prev)), Some(q_before)) => {
                let dt = t - t_prev;
                let qd: [f64; N] = std::array::from_fn(|i| (q[i] - q_before[i]) / (2.0 * dt));
                let status = self.monitor.update(t_prev, &q_prev, &qd, &reading_prev);
                status.is_ok_and(|s| s.event.is_some())
            }
            _ => false,
        };
        self.before = self.previous.map(|p| p.1);
        self.previous = Some((t, *q, reading));
        raised
    }
    fn in_contact(&self) -> bool {
        self.monitor.in_contact()
    }
    fn contact_impulse(&self) -> Option<ContactImpulse<N>> {
        self.monitor.contact_impulse()
    }
    /// A detection at the previous row's instant is known at this row's: one sample, the
    /// sensor's latency ([`SENSOR_LATENCY`](crate::data::SENSOR_LATENCY)), which [`sample`](Self::sample)'s rows carry.
    fn latency(&self) -> f64 {
        0.0
    }
    fn new_recording(&mut self) {
        self.monitor.reset();
        (self.previous, self.before) = (None, None);
    }
}
