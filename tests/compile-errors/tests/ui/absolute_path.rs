dh_dynamics::dh_robot!("/etc/robots/kuka.yaml");

fn main() {}
