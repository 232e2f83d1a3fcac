dh_dynamics::dh_robot!("tests/ui/robots/massless_with_inertia.yaml");

fn main() {}
