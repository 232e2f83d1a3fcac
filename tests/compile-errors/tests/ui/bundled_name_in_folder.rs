// A README-style path in a crate without that folder: the error names the bundled file.
dh_dynamics::dh_robot!("config/kuka_kr1000.yaml");

fn main() {}
