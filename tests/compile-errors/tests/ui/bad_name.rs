dh_dynamics::dh_robot!("tests/ui/robots/bad_name.yaml");

fn main() {}
