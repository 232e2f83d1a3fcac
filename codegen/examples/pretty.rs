fn main() {
    let path = std::env::args().nth(1).unwrap();
    let robot = dh_model::Robot::from_path(&path).unwrap();
    print!("{}", dh_codegen::pretty(&robot, &path));
}
