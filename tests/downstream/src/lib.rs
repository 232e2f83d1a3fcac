//! A user crate: two robots generated in one module, reached through a renamed dependency,
//! in a crate that forbids unsafe code (generated code holds none: the AVX2 copies are taken
//! in `dh_dynamics::dispatch`).

#![forbid(unsafe_code)]

robot_dynamics::dh_robot!("robots/pendulum.yaml");
robot_dynamics::dh_robot!("robots/slider.yaml");
// No such file in this crate: the robot file bundled with dh-dynamics, by name.
robot_dynamics::dh_robot!("kuka_kr1000.yaml", f32, batch);

/// Generic code over any generated robot, through the trait the macro implements.
pub fn compensate<R: robot_dynamics::RobotDynamics<N>, const N: usize>(
    robot: &R,
    raw: robot_dynamics::Wrench,
    q: &[f64; N],
    qd: &[f64; N],
    qdd: &[f64; N],
) -> robot_dynamics::Wrench {
    raw - robot.base_wrench(q, qd, qdd)
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.81;

    #[test]
    fn pendulum_matches_hand_derived_values() {
        // The joint turns about the vertical z0; at q = 0 the COM sits 0.25 m out along x0.
        let (m, lc) = (2.0, 0.25);
        let w = Pendulum::gravity_wrench(&[0.0]);
        assert!((w.force[2] + m * G).abs() < 1e-12);
        // Moment about the sensor origin (0.1 m below {0}) of the weight at x = 0.25.
        assert!((w.moment[1] - m * G * lc).abs() < 1e-12, "{:?}", w.moment);
        // Accelerating about the vertical takes (I + m lc^2) qdd, where I is the rod's yy
        // (y1 is vertical); gravity needs no torque about a vertical axis.
        let tau = Pendulum::joint_torques(&[0.7], &[0.0], &[2.0]);
        let inertia = 0.0416666666666667 + m * lc * lc;
        assert!((tau[0] - inertia * 2.0).abs() < 1e-12, "{tau:?}");
    }

    #[test]
    fn slider_matches_hand_derived_values() {
        let tau = Slider::joint_torques(&[0.3], &[1.0], &[2.0]);
        assert!((tau[0] - 5.0 * (G + 2.0)).abs() < 1e-12);
        let w = Slider::base_wrench(&[0.3], &[1.0], &[2.0]);
        assert!((w.force[2] + 10.0 * G + 5.0 * (G + 2.0)).abs() < 1e-12);
        assert!(
            (w.moment[1] - 10.0 * G * 0.1).abs() < 1e-12,
            "{:?}",
            w.moment
        );
    }

    #[test]
    fn the_bundled_kuka_weighs_its_total_mass_on_the_sensor() {
        use robot_dynamics::RobotDynamics;
        // The KUKA file's gravity is standard gravity, along -z of {0} = {S}.
        let g = 9.80665;
        for q in [[0.0; 6], [0.3, -0.8, 1.1, 0.5, -1.2, 2.0]] {
            let w = KukaKr1000Titan::gravity_wrench(&q);
            let weight = KukaKr1000Titan.total_mass() * g;
            assert!((w.force.z + weight).abs() < 1e-9 * weight, "{w:?}");
            assert!(w.force.x.abs() < 1e-9 * weight && w.force.y.abs() < 1e-9 * weight);
        }
        assert_eq!(KukaKr1000Titan::TOTAL_MASS, 4690.0);
    }

    #[test]
    fn generic_compensation_reads_zero_when_nothing_touches() {
        let raw = Slider::base_wrench(&[0.1], &[0.5], &[-1.0]);
        let compensated = compensate(&Slider, raw, &[0.1], &[0.5], &[-1.0]);
        assert_eq!(compensated, robot_dynamics::Wrench::ZERO);
    }
}
