dh_dynamics::dh_robot!("tests/ui/robots/negative_mass.yaml");

fn main() {}
