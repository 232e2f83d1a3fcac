// The file has an error, but its type still exists: code that uses it reports nothing else.
dh_dynamics::dh_robot!("tests/ui/robots/negative_mass.yaml");

fn main() {
    use dh_dynamics::RobotDynamics;
    let w = BadRobot::base_wrench(&[0.0], &[0.0], &[0.0]);
    let tau = BadRobot.joint_torques(&[0.0], &[0.0], &[0.0]);
    let _ = (w, tau, BadRobot::DOF);
}
