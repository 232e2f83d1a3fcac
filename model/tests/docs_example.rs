//! The example in the format reference (`docs/robot-file.md`) is a valid robot file that means
//! what the page says.

use dh_model::Convention;
use dh_model::Robot;

#[test]
fn the_reference_example_is_a_valid_robot_file() {
    let page = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../docs/robot-file.md"
    ))
    .expect("docs/robot-file.md");
    let start = page.find("```yaml\n").expect("a yaml example") + "```yaml\n".len();
    let end = start + page[start..].find("```").expect("the example ends");
    let robot = Robot::parse("docs/robot-file.md", &page[start..end])
        .unwrap_or_else(|e| panic!("the documented example is refused:\n{e}"));
    assert_eq!(robot.type_name, "TwoLinkArm");
    assert_eq!(robot.convention, Convention::Modified);
    assert_eq!(robot.dof(), 2);
    // Written in millimetres: the sensor sits 50 mm below {0}.
    assert_eq!(robot.sensor.origin.z, -0.05);
}
