dh_dynamics::dh_robot!("tests/ui/robots/several_problems.yaml");

fn main() {}
