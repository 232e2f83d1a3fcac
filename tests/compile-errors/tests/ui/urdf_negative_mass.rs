dh_dynamics::dh_robot!("tests/ui/robots/urdf_negative_mass.urdf");

fn main() {}
