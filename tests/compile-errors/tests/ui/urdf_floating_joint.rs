dh_dynamics::dh_robot!("tests/ui/robots/urdf_floating_joint.urdf");

fn main() {}
