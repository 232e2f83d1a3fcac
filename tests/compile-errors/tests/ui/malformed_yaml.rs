dh_dynamics::dh_robot!("tests/ui/robots/malformed_yaml.yaml");

fn main() {}
