//! Base wrenches of whole logs, eight states per call of the generated batch function
//! (`dh_robot!(.., batch)`): the offline compensation of the case study's recordings.

use crate::{Robot, N};
use dh_dynamics::{Lanes, Wrench};

/// States per call.
const LANES: usize = 8;

/// A joint state: positions, velocities, accelerations.
pub type State = ([f64; N], [f64; N], [f64; N]);

/// `Robot::base_wrench` of every state, in order, bit for bit the same; the last call's
/// missing lanes repeat its last state and are dropped.
pub fn base_wrenches(states: &[State]) -> Vec<Wrench> {
    let mut wrenches = Vec::with_capacity(states.len());
    for chunk in states.chunks(LANES) {
        let lane = |k: usize| &chunk[k.min(chunk.len() - 1)];
        let q = Lanes::gather(&core::array::from_fn::<_, LANES, _>(|k| lane(k).0));
        let qd = Lanes::gather(&core::array::from_fn::<_, LANES, _>(|k| lane(k).1));
        let qdd = Lanes::gather(&core::array::from_fn::<_, LANES, _>(|k| lane(k).2));
        let per_state = Lanes::scatter(&Robot::base_wrench_batch(&q, &qd, &qdd));
        wrenches.extend(
            per_state[..chunk.len()]
                .iter()
                .map(|w| Wrench::from_arrays([w[0], w[1], w[2]], [w[3], w[4], w[5]])),
        );
    }
    wrenches
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_state_gets_its_own_base_wrench() {
        // 19 states: two full calls and a padded one.
        let states: Vec<State> = (0..19)
            .map(|i| {
                let x = i as f64;
                (
                    core::array::from_fn(|j| 0.3 * x - 0.7 * j as f64),
                    core::array::from_fn(|j| 0.1 * x * j as f64 - 1.0),
                    core::array::from_fn(|j| (x - j as f64).sin() * 4.0),
                )
            })
            .collect();
        let batched = base_wrenches(&states);
        assert_eq!(batched.len(), states.len());
        for ((q, qd, qdd), w) in states.iter().zip(&batched) {
            assert_eq!(w.to_array(), Robot::base_wrench(q, qd, qdd).to_array());
        }
        assert!(base_wrenches(&[]).is_empty());
    }
}
