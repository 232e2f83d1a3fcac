dh_dynamics::dh_robot!("tests/ui/robots/urdf_mimic_joint.urdf");

fn main() {}
