dh_dynamics::dh_robot!("tests/ui/robots/unknown_unit.yaml");

fn main() {}
