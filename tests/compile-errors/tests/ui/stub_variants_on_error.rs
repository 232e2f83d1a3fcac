// The file has an error: the variants asked for still exist, so code that uses them reports
// nothing but the file's errors.
dh_dynamics::dh_robot!("tests/ui/robots/negative_mass.yaml", f32, batch);

fn main() {
    let w = BadRobot::base_wrench_f32(&[0.0], &[0.0], &[0.0]);
    let lanes = [dh_dynamics::Lanes::<4>::splat(0.0)];
    let (b, tau) = BadRobot::base_wrench_and_joint_torques_batch(&lanes, &lanes, &lanes);
    let _ = (w, b, tau);
}
