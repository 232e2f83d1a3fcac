dh_dynamics::dh_robot!("tests/ui/robots/urdf_unknown_locked_joint.yaml");

fn main() {}
