dh_dynamics::dh_robot!("tests/ui/robots/urdf_unknown_joint_type.urdf");

fn main() {}
