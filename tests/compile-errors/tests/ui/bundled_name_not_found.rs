// A bare name found neither beside the crate nor among the bundled robot files.
dh_dynamics::dh_robot!("no_such_robot.yaml");

fn main() {}
