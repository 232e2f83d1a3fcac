dh_dynamics::dh_robot!("tests/ui/robots/urdf_branch.urdf");

fn main() {}
