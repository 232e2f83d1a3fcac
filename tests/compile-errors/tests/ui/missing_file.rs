dh_dynamics::dh_robot!("tests/ui/robots/does_not_exist.yaml");

fn main() {}
