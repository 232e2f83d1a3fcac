dh_dynamics::dh_robot!("tests/ui/robots/triangle_inequality.yaml");

fn main() {}
