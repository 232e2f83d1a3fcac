dh_dynamics::dh_robot!("tests/ui/robots/urdf_loop.urdf");

fn main() {}
