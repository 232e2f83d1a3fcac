dh_dynamics::dh_robot!("tests/ui/robots/unknown_key.yaml");

fn main() {}
