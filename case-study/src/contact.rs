//! Where a simulated contact really was, in the sensor's frame {S} at the pose its impulse was
//! measured at, and whether a pusher could have reached it there: the truth every localisation
//! is scored against.

use crate::data::Trial;
use crate::{Robot, N};
use dh_dynamics::model::kinematics::point_in_sensor_frame;
use nalgebra::Vector3;

/// A trial's contact in {S} at one pose.
pub struct TrueContact {
    pub point: Vector3<f64>,
    /// The push's direction (of the trial's length).
    pub push: Vector3<f64>,
}

impl TrueContact {
    /// The contact of `trial` with `robot` at joint positions `q`.
    pub fn at(robot: &dh_dynamics::Robot, q: &[f64; N], trial: &Trial) -> Self {
        let point = point_in_sensor_frame(robot, q, trial.link, &trial.point);
        let ahead = point_in_sensor_frame(robot, q, trial.link, &(trial.point + trial.direction));
        TrueContact {
            point,
            push: ahead - point,
        }
    }

    /// Whether a pusher can reach the contact on `link` at `q`: the point is not inside another
    /// link's capsule and the line it comes in along (4 m of it, sampled every 5 mm) keeps
    /// clear of the other links.
    pub fn reachable(&self, q: &[f64; N], link: usize) -> bool {
        let capsules = Robot::capsules(q);
        (0..800).all(|k| {
            let x = self.point - self.push * (k as f64 * 0.005);
            capsules
                .iter()
                .enumerate()
                .filter(|(i, _)| i + 1 != link)
                .all(|(_, c)| c.is_none_or(|c| c.signed_distance(&x) > 0.0))
        })
    }

    /// How far `point` is from the contact, mm.
    pub fn error_mm(&self, point: &Vector3<f64>) -> f64 {
        (point - self.point).norm() * 1e3
    }
}
