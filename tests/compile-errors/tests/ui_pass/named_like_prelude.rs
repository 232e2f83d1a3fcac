// Robots named `option`, `some` and `none` make types `Option`, `Some` and `None`.
dh_dynamics::dh_robot!("tests/ui_pass/option.yaml");
dh_dynamics::dh_robot!("tests/ui_pass/some.yaml");
dh_dynamics::dh_robot!("tests/ui_pass/none.yaml");

fn main() {
    let a = Option::gravity_wrench(&[0.0]);
    let b = Some::gravity_wrench(&[0.0]);
    let c = None::capsules(&[0.0]);
    assert_eq!(a, b);
    let _ = c;
}
