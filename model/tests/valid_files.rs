//! Files that are valid as people write them: rounded inertias, a byte-order mark.

use dh_model::Robot;

fn plate(xx: &str, zz: &str) -> String {
    format!(
        "name: plate\nconvention: modified\njoints:\n  - {{type: revolute, alpha: 0, a: 0, d: 0, theta: 0, \
         link: {{mass: 1, com: [0, 0, 0], inertia: {{xx: {xx}, yy: {xx}, zz: {zz}}}}}}}\n"
    )
}

#[test]
fn a_thin_plate_rounded_at_any_precision_is_accepted() {
    // 1 kg, 0.1 m x 0.1 m: xx = yy = 1/1200, zz = 1/600, at the limit zz = xx + yy; rounding
    // puts zz just above it.
    for (xx, zz) in [
        ("0.00083333333", "0.0016666667"),
        ("0.000833333", "0.00166667"),
        ("0.0008333", "0.001667"),
        ("0.000833", "0.00167"),
    ] {
        let text = plate(xx, zz);
        Robot::parse("plate.yaml", &text).unwrap_or_else(|e| panic!("{xx}, {zz}: {e}"));
    }
}

#[test]
fn real_violations_are_still_refused_with_the_digits_that_show_them() {
    // 2 % over the limit: more than rounding at three digits explains.
    let error = Robot::parse("plate.yaml", &plate("0.000833", "0.0017")).unwrap_err();
    let message = error.to_string();
    assert!(message.contains("triangle inequality"), "{message}");
    assert!(
        message.contains("0.0017 > 0.000833 + 0.000833"),
        "{message}"
    );
    // Rounding never excuses more than 1 % of the largest moment, even at one digit.
    assert!(Robot::parse("plate.yaml", &plate("0.1", "0.3")).is_err());
    assert!(Robot::parse("plate.yaml", &plate("1", "2.05")).is_err());
}

#[test]
fn a_byte_order_mark_is_accepted() {
    let text = format!("\u{feff}{}", plate("0.000833", "0.00166"));
    let robot = Robot::parse("bom.yaml", &text).unwrap();
    assert_eq!(robot.name, "plate");
}

#[test]
fn a_robot_from_a_path_or_a_string_with_the_macros_errors() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/kuka_kr1000.yaml");
    let robot = Robot::from_path(path).unwrap();
    let text = std::fs::read_to_string(path).unwrap();
    assert_eq!(Robot::from_str(&text).unwrap(), robot);
    assert_eq!(text.parse::<Robot>().unwrap(), robot);
    let error = Robot::from_str("name: arm\nconvention: sideways\njoints: []\n").unwrap_err();
    assert_eq!(
        error.lines()[0],
        "<string>:2:13: convention: unknown value `sideways`; expected one of `modified`, `standard`"
    );
    let missing = Robot::from_path("/no/such/robot.yaml").unwrap_err();
    assert_eq!(
        missing.to_string(),
        "/no/such/robot.yaml: cannot read the robot file: no such file"
    );
    let folder = Robot::from_path(env!("CARGO_MANIFEST_DIR")).unwrap_err();
    assert!(
        folder
            .to_string()
            .ends_with(": cannot read the robot file: it is a directory, not a regular file"),
        "{folder}"
    );
}

#[test]
fn a_urdf_is_known_by_its_content_whatever_its_extension() {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../validation/urdf/ur_description/ur5_robot.urdf"
    );
    let path = std::env::temp_dir().join(format!("dh-model-ur5-{}.xml", std::process::id()));
    std::fs::copy(urdf, &path).unwrap();
    let robot = Robot::from_path(&path);
    std::fs::remove_file(&path).unwrap();
    let (robot, expected) = (robot.unwrap(), Robot::from_path(urdf).unwrap());
    assert_eq!(
        (&robot.joints, &robot.base),
        (&expected.joints, &expected.base)
    );
    assert_eq!(robot.dof(), 6);
}
