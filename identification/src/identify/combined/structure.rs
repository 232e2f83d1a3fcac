//! What the sensor and the joints see together, found as each alone is: both sources'
//! regressors over theta (every body's ten parameters, then each joint's armature, viscous
//! friction and offset) stacked over seeded random states, the base's six rows zero under the
//! drive terms (the motor's torque acts between two links: the base never feels it), the
//! joints' N rows. The combinations both see, those a sensor offset hides from both, and for
//! each combination whether either source alone would have fixed it.

use super::super::identifiability::{confounded_columns, in_row_space, Confounded};
use super::super::torques::data::{extended_regressor, LINEAR_DRIVE_TERMS};
use dh_core::inertia::PARAMETERS;
use dh_model::base_parameters::{combinations_of, full_regressor, preference, BaseParameters};
use dh_model::chain::Chain;
use dh_model::random::SplitMix;
use nalgebra::{DMatrix, DVector};

/// Random states: at least this many, and enough for twice as many base rows as unknowns (the
/// sensor-alone test reads the base rows only); and their seed.
const STATES: usize = 24;
const SEED: u64 = 0xb07b_5eed;

/// Whether one source alone fixes a combination.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SeenAlone {
    /// The base sensor's readings alone (their offsets free).
    pub sensor: bool,
    /// The joint torques alone.
    pub torques: bool,
}

/// The structural analysis of a chain's two sources together.
pub struct Structure {
    /// The combinations of theta that both together see.
    pub analysis: BaseParameters,
    /// Those that a sensor offset hides at every state, in both sources together.
    pub confounded: Vec<Confounded>,
    /// Per combination, whether either source alone would fix it.
    pub alone: Vec<SeenAlone>,
}

/// Both sources' rows at `states` random states: each state's six base rows, then its N
/// joint rows, over theta's columns.
fn stacked(chain: &Chain, states: usize) -> DMatrix<f64> {
    let n = chain.steps.len();
    let bodies = n + 1;
    let columns = PARAMETERS * bodies + LINEAR_DRIVE_TERMS.len() * n;
    let mut random = SplitMix(SEED);
    let rows = 6 + n;
    let mut stacked = DMatrix::zeros(rows * states, columns);
    for s in 0..states {
        let mut draw =
            |scale: f64| -> Vec<f64> { (0..n).map(|_| random.uniform(-scale, scale)).collect() };
        let (q, qd, qdd) = (draw(3.1), draw(2.0), draw(5.0));
        let w = full_regressor(chain, &q, &qd, &qdd);
        stacked
            .view_mut((rows * s, 0), (6, w.ncols()))
            .copy_from(&w);
        let e = extended_regressor(chain, &q, &qd, &qdd);
        stacked
            .view_mut((rows * s + 6, 0), (n, columns))
            .copy_from(&e);
    }
    stacked
}

/// The analysis: drive terms offered first (as the joints' alone), then the links' parameters
/// in the base parameters' order of preference.
pub fn structure(chain: &Chain) -> Structure {
    let n = chain.steps.len();
    let bodies = n + 1;
    let columns = PARAMETERS * bodies + LINEAR_DRIVE_TERMS.len() * n;
    let states = STATES.max(2 * (columns + 6) / 6 + 8);
    let rows = 6 + n;
    let both = stacked(chain, states);
    let drives = PARAMETERS * bodies..columns;
    let analysis = combinations_of(&both, bodies, drives.chain(preference(bodies)));
    let kept = analysis.kept();
    // The offsets' columns (unit in their axis's base rows), then the combinations'.
    let with_offsets = DMatrix::from_fn(both.nrows(), 6 + kept.len(), |r, c| {
        if c < 6 {
            f64::from(u8::from(r % rows == c))
        } else {
            both[(r, kept[c - 6])]
        }
    });
    let confounded = confounded_columns(&with_offsets);
    // Each source alone: the base rows with the offsets beside them, the joint rows alone.
    let base_rows: Vec<usize> = (0..both.nrows()).filter(|r| r % rows < 6).collect();
    let sensor = DMatrix::from_fn(base_rows.len(), columns + 6, |r, c| {
        let row = base_rows[r];
        if c < columns {
            both[(row, c)]
        } else {
            f64::from(u8::from(row % rows == c - columns))
        }
    });
    let joint_rows: Vec<usize> = (0..both.nrows()).filter(|r| r % rows >= 6).collect();
    let torques = DMatrix::from_fn(joint_rows.len(), columns, |r, c| both[(joint_rows[r], c)]);
    let alone = analysis
        .combinations
        .iter()
        .map(|terms| {
            let mut c = DVector::zeros(columns + 6);
            for &(k, a) in terms {
                c[k] = a;
            }
            SeenAlone {
                sensor: in_row_space(&sensor, &c),
                torques: in_row_space(&torques, &c.rows(0, columns).clone_owned()),
            }
        })
        .collect();
    Structure {
        analysis,
        confounded,
        alone,
    }
}
