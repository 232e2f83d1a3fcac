dh_dynamics::dh_robot!("tests/ui/robots/urdf_planar_joint.urdf");

fn main() {}
