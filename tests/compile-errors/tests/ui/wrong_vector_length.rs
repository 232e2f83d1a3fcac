dh_dynamics::dh_robot!("tests/ui/robots/wrong_vector_length.yaml");

fn main() {}
