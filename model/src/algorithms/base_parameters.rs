//! The base parameters: the combinations of inertial parameters that the base sensor sees.
//!
//! The base wrench is linear in every body's ten parameters (mass, first moment and inertia
//! about its frame's origin, the layout of `dh_core::inertia::inertial_parameters`): W(q, qd,
//! qdd) pi. Some columns of W are zero at every state (a parameter the sensor never sees) and
//! some are combinations of others (parameters seen only together). Stacking W over many
//! random states and keeping, in a fixed order of preference, each column that is not a
//! combination of those kept gives P independent columns B; every other column is W_B K, so
//! that W pi = W_B beta with beta = pi_B + K pi_D: the base parameters.

use crate::chain::Chain;
use crate::newton_euler::{joint_torque_regressors, link_regressors};
use crate::random::SplitMix;
use crate::robot::Robot;
use dh_core::inertia::PARAMETERS;
use nalgebra::{DMatrix, DVector};

/// Names of a body's ten parameters (Khalil's: `XX3` is link 3's J_xx about its frame's origin,
/// `MX3` its first moment m c_x, `M3` its mass); body 0 is the base link.
const NAMES: [&str; PARAMETERS] = ["M", "MX", "MY", "MZ", "XX", "XY", "XZ", "YY", "YZ", "ZZ"];

/// States sampled to find the base parameters: at least this many, and enough for twice as
/// many rows (6 each) as columns.
const STATES: usize = 24;

/// A column is kept when what the kept ones leave of it is at least this fraction of it.
const INDEPENDENT: f64 = 1e-7;

/// The random states' seed: fixed, so that the analysis (and the generated code) is the same
/// on every machine.
const SEED: u64 = 0x5eed_0013;

/// Coefficients below this are rounding of zero.
const NEGLIGIBLE: f64 = 1e-10;

/// The base parameters of a chain, each a combination of the full parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseParameters {
    /// Number of bodies (the base link and the N links): 10 * bodies full parameters.
    pub bodies: usize,
    /// For each base parameter, the full parameter it is kept as (an index into the full
    /// vector: body * 10 + k) and every full parameter it combines, with its coefficient (the
    /// kept one's is 1).
    pub combinations: Vec<Vec<(usize, f64)>>,
    /// Full parameters the sensor does not see at all (zero columns).
    pub unseen: Vec<usize>,
}

impl BaseParameters {
    pub fn len(&self) -> usize {
        self.combinations.len()
    }

    pub fn is_empty(&self) -> bool {
        self.combinations.is_empty()
    }

    /// The full parameter each base parameter keeps.
    pub fn kept(&self) -> Vec<usize> {
        self.combinations.iter().map(|c| c[0].0).collect()
    }

    /// beta from the full parameters.
    pub fn values(&self, full: &[f64]) -> Vec<f64> {
        self.combinations
            .iter()
            .map(|c| c.iter().map(|&(k, a)| a * full[k]).sum())
            .collect()
    }

    /// `XX6 - YY6`, `M2 + M3 + 0.36 MX3`: what each base parameter is.
    pub fn formulas(&self) -> Vec<String> {
        self.combinations
            .iter()
            .map(|terms| {
                let mut text = String::new();
                for (i, &(k, a)) in terms.iter().enumerate() {
                    let name = full_name(k);
                    let (sign, magnitude) = if a < 0.0 { ("-", -a) } else { ("+", a) };
                    if i == 0 {
                        text.push_str(&name);
                    } else if (magnitude - 1.0).abs() < 1e-12 {
                        text.push_str(&format!(" {sign} {name}"));
                    } else {
                        text.push_str(&format!(" {sign} {} {name}", shortest(magnitude)));
                    }
                }
                text
            })
            .collect()
    }
}

/// A coefficient within 1e-10 of a number of at most ten significant digits is that number:
/// the coefficients are products of the file's lengths (0.065^2 = 0.004225), and the least
/// squares that finds them leaves a few units in the twelfth digit.
fn tidy(a: f64) -> f64 {
    for digits in 1..=10 {
        if let Ok(rounded) = format!("{a:.*e}", digits - 1).parse::<f64>() {
            if (rounded - a).abs() <= 1e-10 * a.abs() {
                return rounded;
            }
        }
    }
    a
}

/// `MX3` for full index 32.
pub fn full_name(index: usize) -> String {
    format!("{}{}", NAMES[index % PARAMETERS], index / PARAMETERS)
}

/// The fewest digits (up to 12 significant) that give the value back to 1e-12.
fn shortest(v: f64) -> String {
    for digits in 1..=12 {
        let text = format!("{v:.*e}", digits - 1);
        if let Ok(back) = text.parse::<f64>() {
            if (back - v).abs() <= 1e-12 * v.abs() {
                let plain = format!("{back}");
                return if plain.len() <= text.len() + 2 {
                    plain
                } else {
                    text
                };
            }
        }
    }
    format!("{v:e}")
}

/// The robot's full parameters about each body's frame, in the recursion's step frames
/// (`Chain::without_regrouping`): the base link's, then each link's.
pub fn full_parameters(chain: &Chain) -> Vec<f64> {
    let base = chain
        .base
        .as_ref()
        .map(|b| {
            dh_core::inertia::inertial_parameters(b.mass, &b.first_moment, &b.inertia_at_origin)
        })
        .unwrap_or([0.0; PARAMETERS]);
    let mut full = base.to_vec();
    for step in &chain.steps {
        let b = &step.body;
        full.extend(dh_core::inertia::inertial_parameters(
            b.mass,
            &b.first_moment,
            &b.inertia_at_origin,
        ));
    }
    full
}

/// The full base-wrench regressor at one state: 6 rows, 10 * (N + 1) columns.
pub fn full_regressor(chain: &Chain, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64> {
    regressor_matrix(&link_regressors(chain, q, qd, qdd), |v| *v)
}

/// The full joint-torque regressor at one state: N rows (one per joint), 10 * (N + 1) columns
/// in the layout of [`full_regressor`] (the base body's ten are zero): tau = Y pi.
pub fn full_torque_regressor(chain: &Chain, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64> {
    let rows = joint_torque_regressors(chain, q, qd, qdd);
    let bodies = chain.steps.len() + 1;
    DMatrix::from_fn(rows.len(), PARAMETERS * bodies, |i, c| {
        rows[i][c / PARAMETERS][c % PARAMETERS]
    })
}

/// The 6 x 10 (N + 1) matrix of every body's regressor block, `value` reading one entry.
fn regressor_matrix<S>(blocks: &[[[S; PARAMETERS]; 6]], value: impl Fn(&S) -> f64) -> DMatrix<f64> {
    let mut w = DMatrix::zeros(6, PARAMETERS * blocks.len());
    for (body, block) in blocks.iter().enumerate() {
        for (r, row) in block.iter().enumerate() {
            for (k, v) in row.iter().enumerate() {
                w[(r, PARAMETERS * body + k)] = value(v);
            }
        }
    }
    w
}

/// [`full_regressor`] of `L` states at once, lane k of every joint value belonging to state
/// k: the recursion runs on [`Lanes`](dh_core::Lanes), SIMD across the states, and each
/// matrix is bit for bit the single state's.
pub fn full_regressor_lanes<const L: usize>(
    chain: &Chain,
    q: &[dh_core::Lanes<L>],
    qd: &[dh_core::Lanes<L>],
    qdd: &[dh_core::Lanes<L>],
) -> [DMatrix<f64>; L] {
    let blocks = link_regressors(chain, q, qd, qdd);
    core::array::from_fn(|lane| regressor_matrix(&blocks, |v| v.0[lane]))
}

/// [`full_regressor`] of every state, in order, [`BATCH`] states per pass of the recursion
/// ([`full_regressor_lanes`]); `state(k)` gives state k's positions, velocities and
/// accelerations.
pub fn full_regressors(
    chain: &Chain,
    count: usize,
    mut state: impl FnMut(usize) -> [Vec<f64>; 3],
) -> Vec<DMatrix<f64>> {
    let n = chain.steps.len();
    let mut out = Vec::with_capacity(count);
    for start in (0..count).step_by(BATCH) {
        let states: Vec<[Vec<f64>; 3]> = (start..(start + BATCH).min(count))
            .map(&mut state)
            .collect();
        // Missing lanes of the last pass repeat its last state and are dropped.
        let lanes = |part: usize| -> Vec<dh_core::Lanes<BATCH>> {
            (0..n)
                .map(|j| {
                    dh_core::Lanes(core::array::from_fn(|k| {
                        states[k.min(states.len() - 1)][part][j]
                    }))
                })
                .collect()
        };
        let matrices = full_regressor_lanes(chain, &lanes(0), &lanes(1), &lanes(2));
        out.extend(matrices.into_iter().take(states.len()));
    }
    out
}

/// States per pass of [`full_regressors`] (two SSE2 registers per value on baseline x86-64).
pub const BATCH: usize = 4;

/// The order in which columns are offered: the inertia and the first moments across the
/// axis (XX, XY, XZ, YZ, ZZ, MX, MY) from the flange in, then YY, MZ and M from the base out,
/// so that (as in the classical regrouping) YY joins XX, and MZ and M join the link before.
pub fn preference(bodies: usize) -> Vec<usize> {
    let mut order = Vec::with_capacity(PARAMETERS * bodies);
    for body in (0..bodies).rev() {
        order.extend([4, 5, 6, 8, 9, 1, 2].map(|k| PARAMETERS * body + k));
    }
    for body in 0..bodies {
        order.extend([7, 3, 0].map(|k| PARAMETERS * body + k));
    }
    order
}

/// The full regressor stacked over `states` seeded random states (6 rows each; angles over
/// almost a whole turn, speeds to 2, accelerations to 5): what the base-parameter analysis and
/// the identification's confounding analysis read.
pub fn random_stacked_regressor(chain: &Chain, states: usize, seed: u64) -> DMatrix<f64> {
    let n = chain.steps.len();
    let columns = PARAMETERS * (n + 1);
    let mut random = SplitMix(seed);
    let mut stacked = DMatrix::zeros(6 * states, columns);
    let regressors = full_regressors(chain, states, |_| {
        let q: Vec<f64> = (0..n).map(|_| random.uniform(-3.1, 3.1)).collect();
        let qd: Vec<f64> = (0..n).map(|_| random.uniform(-2.0, 2.0)).collect();
        let qdd: Vec<f64> = (0..n).map(|_| random.uniform(-5.0, 5.0)).collect();
        [q, qd, qdd]
    });
    for (s, w) in regressors.iter().enumerate() {
        stacked.view_mut((6 * s, 0), (6, columns)).copy_from(w);
    }
    stacked
}

/// Greedy selection of independent columns of `matrix`, offered in `order`: a column is kept
/// when what the kept ones leave of it (Gram-Schmidt twice against their orthonormal basis)
/// is more than `tolerance` of its norm. Returns the kept and the dependent columns, each in
/// the order offered; a zero column counts as dependent.
pub fn independent_columns(
    matrix: &DMatrix<f64>,
    order: impl IntoIterator<Item = usize>,
    tolerance: f64,
) -> (Vec<usize>, Vec<usize>) {
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut kept = Vec::new();
    let mut dependent = Vec::new();
    for k in order {
        let norm = matrix.column(k).norm();
        if norm == 0.0 || !norm.is_finite() {
            dependent.push(k);
            continue;
        }
        let mut rest = matrix.column(k) / norm;
        for _ in 0..2 {
            for b in &basis {
                let along = b.dot(&rest);
                rest -= b * along;
            }
        }
        if rest.norm() > tolerance {
            basis.push(&rest / rest.norm());
            kept.push(k);
        } else {
            dependent.push(k);
        }
    }
    (kept, dependent)
}

/// The base parameters of `robot` (its chain without regrouping).
pub fn base_parameters(robot: &Robot) -> BaseParameters {
    let chain = Chain::without_regrouping(robot);
    let n = chain.steps.len();
    let bodies = n + 1;
    let columns = PARAMETERS * bodies;
    let states = STATES.max(2 * columns / 6 + 8);
    let stacked = random_stacked_regressor(&chain, states, SEED);
    combinations_of(&stacked, bodies, preference(bodies))
}

/// The independent columns of a regressor stacked over random states and every other column
/// as their combination (`bodies` is recorded as is): zero columns are unseen, the rest are
/// offered in `order` to [`independent_columns`]. Column indices past the bodies' 10 per body
/// (a joint-torque regressor's drive terms) are kept as given.
pub fn combinations_of(
    stacked: &DMatrix<f64>,
    bodies: usize,
    order: impl IntoIterator<Item = usize>,
) -> BaseParameters {
    let columns = stacked.ncols();
    let norms: Vec<f64> = (0..columns).map(|k| stacked.column(k).norm()).collect();
    let largest = norms.iter().fold(0.0f64, |m, v| m.max(*v));
    let unseen: Vec<usize> = (0..columns)
        .filter(|&k| norms[k] <= 1e-12 * largest.max(f64::MIN_POSITIVE))
        .collect();
    let offered = order.into_iter().filter(|k| !unseen.contains(k));
    let (kept, dependent) = independent_columns(stacked, offered, INDEPENDENT);
    // Each dependent column as a combination of the kept ones: W_B K = W_D.
    let w_b = DMatrix::from_columns(&kept.iter().map(|&k| stacked.column(k)).collect::<Vec<_>>());
    let qr = w_b.qr();
    let (q_t, r) = (qr.q().transpose(), qr.r());
    let mut combinations: Vec<Vec<(usize, f64)>> = kept.iter().map(|&k| vec![(k, 1.0)]).collect();
    for &d in &dependent {
        let Some(coefficients) = r.solve_upper_triangular(&(&q_t * stacked.column(d))) else {
            continue;
        };
        for (j, &a) in coefficients.iter().enumerate() {
            // Relative to the columns' sizes: a coefficient that moves nothing is rounding.
            if (a * norms[kept[j]]).abs() > NEGLIGIBLE * norms[d] {
                combinations[j].push((d, tidy(a)));
            }
        }
    }
    for terms in &mut combinations {
        terms[1..].sort_by_key(|&(k, _)| k);
    }
    BaseParameters {
        bodies,
        combinations,
        unseen,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::newton_euler::reference;
    use crate::robot_file::read::parse_robot;

    /// One joint about the vertical through the sensor's origin, on a base link: by hand, the
    /// sensor sees the weight (both bodies' masses together: M0 + M1), the base link's first
    /// moments across gravity (MX0, MY0), the link's (MX1, MY1: centripetal and tangential
    /// forces), and of the link's inertia only what turning about z moves (XZ1, YZ1, ZZ1).
    #[test]
    fn a_vertical_joint_shows_eight_parameters() {
        let text = "name: turntable\nconvention: modified\n\
            base: {mass: 5, com: [0.1, 0.2, -0.1], inertia: {xx: 1, yy: 1, zz: 1}}\n\
            joints:\n  - {type: revolute, alpha: 0, a: 0, d: 0, theta: 0, \
            link: {mass: 3, com: [0.2, 0.1, 0.3], inertia: {xx: 0.2, yy: 0.3, zz: 0.25, xz: 0.01}}}\n";
        let robot = parse_robot("t.yaml", text).unwrap();
        let base = base_parameters(&robot);
        let mut formulas = base.formulas();
        formulas.sort();
        assert_eq!(
            formulas,
            ["M0 + M1", "MX0", "MX1", "MY0", "MY1", "XZ1", "YZ1", "ZZ1"],
            "{:?}",
            base.combinations
        );
        let mut unseen: Vec<String> = base.unseen.iter().map(|&k| full_name(k)).collect();
        unseen.sort();
        assert_eq!(
            unseen,
            ["MZ0", "MZ1", "XX0", "XX1", "XY0", "XY1", "XZ0", "YY0", "YY1", "YZ0", "ZZ0"]
        );
    }

    /// W_B beta is the base wrench, on states the analysis never drew.
    #[test]
    fn the_base_regressor_times_the_base_parameters_is_the_base_wrench() {
        for file in ["kuka_kr1000.yaml", "franka_panda.yaml", "stanford_arm.yaml"] {
            let path = format!("{}/../robots/{file}", env!("CARGO_MANIFEST_DIR"));
            let robot = parse_robot(file, &std::fs::read_to_string(path).unwrap()).unwrap();
            let chain = Chain::without_regrouping(&robot);
            let base = base_parameters(&robot);
            let beta = DVector::from_vec(base.values(&full_parameters(&chain)));
            let kept = base.kept();
            let n = robot.dof();
            let mut random = SplitMix(7);
            for _ in 0..50 {
                let q: Vec<f64> = (0..n).map(|_| random.uniform(-6.0, 6.0)).collect();
                let qd: Vec<f64> = (0..n).map(|_| random.uniform(-3.0, 3.0)).collect();
                let qdd: Vec<f64> = (0..n).map(|_| random.uniform(-8.0, 8.0)).collect();
                let w = full_regressor(&chain, &q, &qd, &qdd);
                let w_b =
                    DMatrix::from_columns(&kept.iter().map(|&k| w.column(k)).collect::<Vec<_>>());
                let predicted = w_b * &beta;
                let truth = reference(&chain, &q, &qd, &qdd);
                let expected: Vec<f64> = truth
                    .force
                    .iter()
                    .chain(truth.moment.iter())
                    .copied()
                    .collect();
                let scale = expected.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                for (a, b) in predicted.iter().zip(&expected) {
                    assert!((a - b).abs() <= 1e-12 * scale, "{file}: {a} vs {b}");
                }
            }
            assert!(
                base.len() < 10 * (n + 1),
                "{file}: {} base parameters",
                base.len()
            );
        }
    }

    #[test]
    fn batched_regressors_are_the_single_ones_bit_for_bit() {
        let path = format!("{}/../robots/franka_panda.yaml", env!("CARGO_MANIFEST_DIR"));
        let robot =
            parse_robot("franka_panda.yaml", &std::fs::read_to_string(path).unwrap()).unwrap();
        let chain = Chain::without_regrouping(&robot);
        let n = robot.dof();
        let mut random = SplitMix(21);
        // 11 states: two full passes and a padded one; angles up to two turns.
        let states: Vec<[Vec<f64>; 3]> = (0..11)
            .map(|_| [12.0, 3.0, 8.0].map(|r| (0..n).map(|_| random.uniform(-r, r)).collect()))
            .collect();
        let batched = full_regressors(&chain, states.len(), |k| states[k].clone());
        assert_eq!(batched.len(), states.len());
        for ([q, qd, qdd], w) in states.iter().zip(&batched) {
            let single = full_regressor(&chain, q, qd, qdd);
            assert!(single
                .iter()
                .zip(w.iter())
                .all(|(a, b)| a.to_bits() == b.to_bits()));
        }
        assert!(full_regressors(&chain, 0, |_| unreachable!()).is_empty());
    }
}
