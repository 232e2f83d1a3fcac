dh_dynamics::dh_robot!("tests/ui/robots/non_finite.yaml");

fn main() {}
