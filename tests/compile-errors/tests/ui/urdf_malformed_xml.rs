dh_dynamics::dh_robot!("tests/ui/robots/urdf_malformed_xml.urdf");

fn main() {}
