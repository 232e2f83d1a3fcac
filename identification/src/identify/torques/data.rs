//! The joint torques' data: what each joint's torque is linear in, which of those terms the
//! torques can tell apart, and each joint's square-root information.
//!
//! The unknowns are theta: every body's ten parameters (as the base-wrench path keeps them,
//! `Chain::without_regrouping`), then each joint's armature, viscous friction and offset
//! (linear in the torque), and apart from theta each joint's Coulomb friction, whose column
//! tanh(qd / smoothing) depends on the smoothing searched for. The torque is
//! `E(q, qd, qdd) theta + coulomb * tanh(qd / smoothing)`; E over random states shows which
//! combinations of theta the joints see (`combinations_of`, the base-parameter analysis).

use super::super::square_root::AxisFactor;
use dh_core::inertia::PARAMETERS;
use dh_model::base_parameters::{
    combinations_of, full_parameters, full_torque_regressor, preference, BaseParameters,
};
use dh_model::chain::Chain;
use dh_model::random::SplitMix;
use dh_model::Robot;
use nalgebra::DMatrix;

/// Drive terms linear in the torque, per joint, in theta's order after the bodies.
pub const LINEAR_DRIVE_TERMS: [&str; 3] = ["armature", "viscous", "offset"];

/// How much better than the file's a smoothing must explain a joint's torque to replace it,
/// in units of the noise variance: the 0.1 % point of chi-square with one degree of freedom
/// (one parameter more).
pub const SMOOTHING_EVIDENCE: f64 = 10.83;

/// Smoothing speeds tried for each joint's Coulomb friction, rad/s (m/s), besides the file's:
/// the R10 series (ten steps a decade, 26 % apart) from 0.005 to 0.2. Coarser costs accuracy:
/// a Panda whose drives turn over 0.03 rad/s, fitted from a grid a factor 2 to 2.5 apart
/// (0.02, 0.05), misses held-out torques by up to 1.1 x the noise.
pub const SMOOTHING_GRID: [f64; 17] = [
    0.005, 0.0063, 0.008, 0.01, 0.0125, 0.016, 0.02, 0.025, 0.032, 0.04, 0.05, 0.063, 0.08, 0.1,
    0.125, 0.16, 0.2,
];

/// Beyond these magnitudes a sample is no robot's: |q|, |qd|, |qdd|, |tau| (as the sensor
/// path's limits).
const SAMPLE_LIMITS: [f64; 4] = [1e4, 1e4, 1e6, 1e10];

/// The structural analysis's random states: at least this many, and its seed.
const STATES: usize = 24;
const SEED: u64 = 0x7042_0e5d;

/// One contact-free sample: the joint state and the joint (drive) torques read.
#[derive(Clone, Copy, Debug)]
pub struct TorqueSample<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
    pub tau: &'a [f64],
}

/// Index in theta of joint `joint`'s linear drive term `term` (of [`LINEAR_DRIVE_TERMS`]).
pub fn drive_index(bodies: usize, joint: usize, term: usize) -> usize {
    PARAMETERS * bodies + LINEAR_DRIVE_TERMS.len() * joint + term
}

/// E at one state: the joint-torque regressor (N rows, 10 per body), then each joint's
/// armature (qdd), viscous (qd) and offset (1) columns, non-zero in its own row only.
pub fn extended_regressor(chain: &Chain, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64> {
    let n = chain.steps.len();
    let bodies = n + 1;
    let y = full_torque_regressor(chain, q, qd, qdd);
    let mut e = DMatrix::zeros(n, PARAMETERS * bodies + LINEAR_DRIVE_TERMS.len() * n);
    e.columns_mut(0, PARAMETERS * bodies).copy_from(&y);
    for i in 0..n {
        e[(i, drive_index(bodies, i, 0))] = qdd[i];
        e[(i, drive_index(bodies, i, 1))] = qd[i];
        e[(i, drive_index(bodies, i, 2))] = 1.0;
    }
    e
}

/// Which combinations of theta the joint torques see, from E stacked over seeded random
/// states. The drive terms are offered first, so that where a drive term and a link's
/// parameter move a joint alike (the first joint's armature and its link's ZZ about a
/// vertical axis) the combination is named after the drive term.
pub fn torque_parameters(chain: &Chain) -> BaseParameters {
    let n = chain.steps.len();
    let bodies = n + 1;
    let columns = PARAMETERS * bodies + LINEAR_DRIVE_TERMS.len() * n;
    let states = STATES.max(2 * columns / n + 8);
    let mut random = SplitMix(SEED);
    let mut stacked = DMatrix::zeros(n * states, columns);
    for s in 0..states {
        let mut draw =
            |scale: f64| -> Vec<f64> { (0..n).map(|_| random.uniform(-scale, scale)).collect() };
        let (q, qd, qdd) = (draw(3.1), draw(2.0), draw(5.0));
        let e = extended_regressor(chain, &q, &qd, &qdd);
        stacked.view_mut((n * s, 0), (n, columns)).copy_from(&e);
    }
    let drives = PARAMETERS * bodies..columns;
    combinations_of(&stacked, bodies, drives.chain(preference(bodies)))
}

/// theta of the file: its bodies, then each joint's armature, viscous friction and offset.
pub fn file_theta(robot: &Robot, chain: &Chain) -> Vec<f64> {
    let mut theta = full_parameters(chain);
    for joint in &robot.joints {
        let d = &joint.drive;
        theta.extend([d.armature, d.friction.viscous, d.friction.offset]);
    }
    theta
}

/// Each joint's square-root information over the columns: the P kept columns of E (joint i's
/// row), tanh(qd_i / s) for each of its smoothing candidates s, and the target: the torque
/// less the file's model without its Coulomb friction (E_B beta_file).
pub struct TorqueData {
    pub channels: Vec<AxisFactor>,
    pub count: usize,
    /// P, the combinations the torques see.
    pub base: usize,
    /// Per joint, the smoothing candidates (the file's first, then [`SMOOTHING_GRID`]).
    pub candidates: Vec<Vec<f64>>,
}

impl TorqueData {
    /// The factors over `samples`, each checked first (an error names the first bad one).
    pub fn accumulate<'a>(
        chain: &Chain,
        kept: &[usize],
        beta_file: &[f64],
        candidates: Vec<Vec<f64>>,
        samples: impl IntoIterator<Item = TorqueSample<'a>>,
    ) -> Result<TorqueData, String> {
        let mut accumulator = TorqueAccumulator::new(chain, kept, beta_file, candidates);
        for (index, sample) in samples.into_iter().enumerate() {
            accumulator.push(index, &sample)?;
        }
        accumulator.finish()
    }

    /// What least squares over joint i's rows alone leaves (every column free, its Coulomb
    /// column at candidate `choice`): the factor's last diagonal. A joint's smoothing shows in
    /// its own torque; its own fit decides it without the other joints'.
    pub fn channel_residual(&self, i: usize, choice: usize) -> f64 {
        let r = &self.channels[i].r;
        let last = r.ncols() - 1;
        let columns: Vec<usize> = (0..self.base).chain([self.base + choice, last]).collect();
        let picked = DMatrix::from_fn(r.nrows(), columns.len(), |row, k| r[(row, columns[k])]);
        let factor = super::super::square_root::triangular_factor(&picked);
        let end = columns.len() - 1;
        factor[(end, end)].abs()
    }

    /// Each joint's smoothing candidate: the file's (the first), unless the one whose least
    /// squares over that joint's rows leaves the smallest residual explains more than noise
    /// would: its residual's square smaller than the file's by more than
    /// [`SMOOTHING_EVIDENCE`] times the noise variance that its residual shows. A joint whose
    /// Coulomb friction is near its torque noise cannot tell one smoothing from another, and a
    /// smoothing fitted to noise turns the friction wrongly at every reversal.
    pub fn search_smoothing(&self) -> Vec<usize> {
        // Each fit has the base combinations, one Coulomb column and the target.
        let dof = self.count.saturating_sub(self.base + 1).max(1) as f64;
        (0..self.channels.len())
            .map(|i| {
                let mut best = (f64::INFINITY, 0);
                for g in 0..self.choices() {
                    let residual = self.channel_residual(i, g);
                    if residual < best.0 {
                        best = (residual, g);
                    }
                }
                let file = self.channel_residual(i, 0);
                let variance = best.0 * best.0 / dof;
                let evidence = file * file - best.0 * best.0;
                match evidence > SMOOTHING_EVIDENCE * variance {
                    true => best.1,
                    false => 0,
                }
            })
            .collect()
    }

    /// Smoothing candidates per joint.
    pub fn choices(&self) -> usize {
        self.candidates[0].len()
    }

    /// |residual|^2 of joint i's torque for a fit: `delta_beta` from the file's beta and the
    /// Coulomb friction `coulomb` with candidate `choice`.
    pub fn residual_square(
        &self,
        i: usize,
        delta_beta: &[f64],
        coulomb: f64,
        choice: usize,
    ) -> f64 {
        let mut x = vec![0.0; self.base + self.choices()];
        x[..self.base].copy_from_slice(delta_beta);
        x[self.base + choice] = coulomb;
        self.channels[i].residual_square(&x)
    }

    /// The rows of every joint weighted by 1 / sigma of that joint, with each joint's Coulomb
    /// column at its chosen candidate, in one triangular factor over: the P combinations, the
    /// N Coulomb frictions' changes from the file's `coulomb`, the target.
    pub fn weighted(&self, sigma: &[f64], choice: &[usize], coulomb: &[f64]) -> DMatrix<f64> {
        let (p, n) = (self.base, self.channels.len());
        let k = p + self.choices() + 1;
        let columns = p + n + 1;
        let mut stacked = DMatrix::zeros(n * k, columns);
        for (i, channel) in self.channels.iter().enumerate() {
            let scale = 1.0 / sigma[i];
            let turn = p + choice[i];
            for r in 0..k {
                let row = i * k + r;
                for j in 0..p {
                    stacked[(row, j)] = scale * channel.r[(r, j)];
                }
                stacked[(row, p + i)] = scale * channel.r[(r, turn)];
                // The file's Coulomb friction at this smoothing is part of what is known.
                let target = channel.r[(r, k - 1)] - coulomb[i] * channel.r[(r, turn)];
                stacked[(row, columns - 1)] = scale * target;
            }
        }
        super::super::square_root::triangular_factor(&stacked)
    }
}

/// The factors as samples arrive one at a time: `kept` are the columns of E that the fit's
/// combinations keep, `beta_file` their values in the file.
pub struct TorqueAccumulator<'c> {
    chain: &'c Chain,
    kept: &'c [usize],
    beta_file: &'c [f64],
    data: TorqueData,
}

impl<'c> TorqueAccumulator<'c> {
    pub fn new(
        chain: &'c Chain,
        kept: &'c [usize],
        beta_file: &'c [f64],
        candidates: Vec<Vec<f64>>,
    ) -> Self {
        let n = chain.steps.len();
        let base = kept.len();
        let width = base + candidates[0].len() + 1;
        TorqueAccumulator {
            chain,
            kept,
            beta_file,
            data: TorqueData {
                channels: (0..n).map(|_| AxisFactor::new(width)).collect(),
                count: 0,
                base,
                candidates,
            },
        }
    }

    /// Sample `index`, checked first.
    pub fn push(&mut self, index: usize, sample: &TorqueSample) -> Result<(), String> {
        let n = self.chain.steps.len();
        checked(index, sample, n)?;
        let e = extended_regressor(self.chain, sample.q, sample.qd, sample.qdd);
        let data = &mut self.data;
        for (i, channel) in data.channels.iter_mut().enumerate() {
            let row: Vec<f64> = self.kept.iter().map(|&c| e[(i, c)]).collect();
            let predicted: f64 = row.iter().zip(self.beta_file).map(|(w, b)| w * b).sum();
            let turns = data.candidates[i].iter().map(|s| (sample.qd[i] / s).tanh());
            channel.push(
                row.iter()
                    .copied()
                    .chain(turns)
                    .chain(std::iter::once(sample.tau[i] - predicted)),
            );
        }
        data.count += 1;
        Ok(())
    }

    pub fn finish(mut self) -> Result<TorqueData, String> {
        for channel in &mut self.data.channels {
            channel.flush();
        }
        if self.data.count == 0 {
            return Err("no samples".into());
        }
        Ok(self.data)
    }
}

/// An error naming the first bad value of sample `index`.
pub fn checked(index: usize, sample: &TorqueSample, n: usize) -> Result<(), String> {
    let parts: [(&str, &[f64], f64); 4] = [
        ("q", sample.q, SAMPLE_LIMITS[0]),
        ("qd", sample.qd, SAMPLE_LIMITS[1]),
        ("qdd", sample.qdd, SAMPLE_LIMITS[2]),
        ("tau", sample.tau, SAMPLE_LIMITS[3]),
    ];
    for (what, values, limit) in parts {
        if values.len() != n {
            return Err(format!("sample {index} has not {n} {what} values"));
        }
        if let Some(v) = values.iter().find(|v| !v.is_finite() || v.abs() > limit) {
            return Err(format!(
                "sample {index}: {what} holds {v:e}, which is not finite or beyond {limit:e}"
            ));
        }
    }
    Ok(())
}
