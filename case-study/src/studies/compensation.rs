//! The compensation's errors, the article's Table 2: the theoretical base wrench against the
//! simulated sensor on the recorded trajectory (100 max_t |theory - simulation| divided by
//! max_t |simulation|, per axis), for the simulator's exact joint state and for a state
//! estimated from the encoder positions alone, and the compensated reading (raw -
//! compensation).

use crate::batch::{base_wrenches, State};
use crate::data::{self, Sample};
use crate::measurement::estimate;
use crate::{Robot, AXES, N};
use dh_dynamics::Wrench;

/// The article's Table 2 gives maximum errors between these values over the six axes.
pub const ARTICLE_RANGE_PCT: (f64, f64) = (2.478, 4.967);

/// max_t |simulation - theory|, per axis: the compensated reading's largest excursion.
pub fn residual_max(theory: &[Wrench], simulation: &[Wrench]) -> [f64; 6] {
    std::array::from_fn(|axis| {
        theory
            .iter()
            .zip(simulation)
            .map(|(a, b)| (b.to_array()[axis] - a.to_array()[axis]).abs())
            .fold(0.0, f64::max)
    })
}

/// [`residual_max`] in percent of max_t |simulation|, per axis.
pub fn table2(theory: &[Wrench], simulation: &[Wrench]) -> [f64; 6] {
    let worst = residual_max(theory, simulation);
    std::array::from_fn(|axis| {
        let peak = simulation
            .iter()
            .map(|b| b.to_array()[axis].abs())
            .fold(0.0, f64::max);
        100.0 * worst[axis] / peak.max(f64::MIN_POSITIVE)
    })
}

/// The compensation on the recorded trajectory: theory against the simulated sensor, for the
/// simulator's exact joint state and for a state estimated from the encoder positions alone.
pub struct CompensationStudy {
    pub samples: Vec<Sample>,
    /// The simulated sensor at each logged step.
    pub simulation: Vec<Wrench>,
    /// The compensation from the simulator's exact joint state.
    pub exact: Vec<Wrench>,
    /// The compensation from 1 kHz encoder positions ([`estimate`]).
    pub estimated: Vec<Wrench>,
    /// [`table2`] for each.
    pub exact_errors: [f64; 6],
    pub estimated_errors: [f64; 6],
    /// [`residual_max`] for each.
    pub residual: [f64; 6],
    pub residual_estimated: [f64; 6],
}

impl CompensationStudy {
    /// The study on the committed recording ([`data::load_simulation`],
    /// [`data::load_encoder`]).
    pub fn run() -> Result<Self, String> {
        let (dt, positions) = data::load_encoder()?;
        Self::new(data::load_simulation()?, dt, &positions)
    }

    /// Compares the compensation with the simulation's `samples`, the estimated state from
    /// the encoder `positions` sampled every `dt`.
    pub fn new(samples: Vec<Sample>, dt: f64, positions: &[[f64; N]]) -> Result<Self, String> {
        let simulation: Vec<Wrench> = samples.iter().map(|s| s.sensor).collect();
        let exact_states: Vec<State> = samples.iter().map(|s| (s.q, s.qd, s.qdd)).collect();
        let estimated_states: Vec<State> = samples
            .iter()
            .map(|s| {
                let k = (s.t / dt).round() as usize;
                let (qd, qdd) = estimate(positions, k, dt)
                    .ok_or(format!("no encoder history at t = {}", s.t))?;
                Ok((positions[k], qd, qdd))
            })
            .collect::<Result<_, String>>()?;
        let (exact, estimated) = (
            base_wrenches(&exact_states),
            base_wrenches(&estimated_states),
        );
        Ok(CompensationStudy {
            exact_errors: table2(&exact, &simulation),
            estimated_errors: table2(&estimated, &simulation),
            residual: residual_max(&exact, &simulation),
            residual_estimated: residual_max(&estimated, &simulation),
            samples,
            simulation,
            exact,
            estimated,
        })
    }

    /// Table 2 for the exact and the estimated state, and the compensated reading's maxima.
    pub fn report(&self, out: &mut String) {
        outln!(
            out,
            "KUKA KR 1000 titan case study: {} logged steps over {:.1} s, MuJoCo simulation as the reference",
            self.samples.len(),
            self.samples.last().map_or(0.0, |s| s.t)
        );
        write_table(
            out,
            "Table 2, simulator's exact joint state (max error per axis):",
            &self.exact_errors,
        );
        write_table(
            out,
            "Table 2, velocities and accelerations estimated from 1 kHz encoder positions:",
            &self.estimated_errors,
        );
        outln!(
            out,
            "\nCompensated reading raw - compensation, max |.| per axis:"
        );
        write_residual(out, "exact state:    ", &self.residual);
        write_residual(out, "estimated state:", &self.residual_estimated);
    }

    /// `summary.json`'s `robot`, `samples`, Table 2 for both states, the compensated
    /// reading's maxima and the article's range.
    pub fn summary(&self) -> serde_json::Value {
        let split = |v: &[f64; 6], first: &str, second: &str| serde_json::json!({ first: v[..3].to_vec(), second: v[3..].to_vec() });
        let mut estimated_state = split(
            &self.estimated_errors,
            "force_error_pct",
            "moment_error_pct",
        );
        estimated_state["estimator"] =
            "second-order backward differences of 1 kHz joint positions".into();
        serde_json::json!({
            "robot": Robot::NAME,
            "samples": self.samples.len(),
            "table2": split(&self.exact_errors, "force_error_pct", "moment_error_pct"),
            "table2_estimated_state": estimated_state,
            "residual_max": split(&self.residual, "force_n", "moment_nm"),
            "residual_max_estimated_state": split(&self.residual_estimated, "force_n", "moment_nm"),
            "article_table2_range_pct": [ARTICLE_RANGE_PCT.0, ARTICLE_RANGE_PCT.1],
        })
    }
}

fn write_table(out: &mut String, title: &str, errors: &[f64; 6]) {
    outln!(out, "\n{title}");
    outln!(out, "  axis       ours [%]    article [%]");
    for (axis, e) in AXES.iter().zip(errors) {
        outln!(
            out,
            "  {axis:<4} {e:>14.3e}    {:.3} to {:.3}",
            ARTICLE_RANGE_PCT.0,
            ARTICLE_RANGE_PCT.1
        );
    }
}

/// One state's compensated maxima: forces, then moments.
fn write_residual(out: &mut String, state: &str, r: &[f64; 6]) {
    outln!(
            out,
        "  {state} force [N] {:>10.3e} {:>10.3e} {:>10.3e}   moment [N*m] {:>10.3e} {:>10.3e} {:>10.3e}",
        r[0], r[1], r[2], r[3], r[4], r[5]
    );
}
