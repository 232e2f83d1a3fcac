dh_dynamics::dh_robot!("tests/ui/robots/negative_principal_moment.yaml");

fn main() {}
