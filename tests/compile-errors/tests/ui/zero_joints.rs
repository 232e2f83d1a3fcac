dh_dynamics::dh_robot!("tests/ui/robots/zero_joints.yaml");

fn main() {}
