dh_dynamics::dh_robot!("tests/ui/robots/urdf_zero_axis.urdf");

fn main() {}
