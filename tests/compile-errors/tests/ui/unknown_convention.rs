dh_dynamics::dh_robot!("tests/ui/robots/unknown_convention.yaml");

fn main() {}
