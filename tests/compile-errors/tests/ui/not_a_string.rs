dh_dynamics::dh_robot!(robots / kuka);

fn main() {}
