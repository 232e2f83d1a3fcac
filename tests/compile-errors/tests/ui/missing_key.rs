dh_dynamics::dh_robot!("tests/ui/robots/missing_key.yaml");

fn main() {}
