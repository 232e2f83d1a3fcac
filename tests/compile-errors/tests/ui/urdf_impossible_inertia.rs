dh_dynamics::dh_robot!("tests/ui/robots/urdf_impossible_inertia.urdf");

fn main() {}
