//! Hostile robot files are refused with a clear error before they cost much: size, nesting
//! and alias fan-out are bounded, and a file with hundreds of problems reports the first few.
//! (Times are measured in BENCHMARKS.md, not asserted here.)

use dh_model::urdf::{parse_urdf, UrdfOptions};
use dh_model::Robot;

const PENDULUM: &str = include_str!("../../tests/downstream/robots/pendulum.yaml");

fn problems(text: &str) -> Vec<String> {
    Robot::parse("hostile.yaml", text).unwrap_err().lines()
}

#[test]
fn an_alias_fan_out_is_refused_at_the_value_budget() {
    // 10 000 numbers, named once and repeated 10 000 times: 1e8 values from 50 KB.
    let numbers: Vec<String> = (0..10_000).map(|i| i.to_string()).collect();
    let text = PENDULUM.replace(
        "name: pendulum",
        &format!(
            "name: pendulum\ndescription: [&a [{}], {}]",
            numbers.join(", "),
            vec!["*a"; 9_999].join(", ")
        ),
    );
    let lines = problems(&text);
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0].contains("expands to more than 200000 values"),
        "{}",
        lines[0]
    );
    assert!(lines[0].starts_with("hostile.yaml:3:"), "{}", lines[0]);
}

#[test]
fn deep_nesting_is_refused_before_parsing() {
    let text = format!(
        "{PENDULUM}\nextra: {}{}\n",
        "[".repeat(100_000),
        "]".repeat(100_000)
    );
    let lines = problems(&text);
    assert_eq!(lines.len(), 1);
    assert!(
        lines[0].contains("nested more than 32 levels deep"),
        "{}",
        lines[0]
    );
    // Brackets inside quotes and comments are not nesting.
    let quoted = PENDULUM.replace(
        "name: pendulum",
        &format!(
            "name: pendulum\ndescription: \"{}\" # {}",
            "[".repeat(100),
            "{".repeat(100)
        ),
    );
    Robot::parse("quoted.yaml", &quoted).unwrap();
}

#[test]
fn a_file_over_a_mebibyte_is_refused_unread() {
    let text = format!("{PENDULUM}#{}\n", "x".repeat(1 << 20));
    let lines = problems(&text);
    assert!(
        lines[0].contains("may be at most 1048576 bytes"),
        "{}",
        lines[0]
    );
}

#[test]
fn hundreds_of_problems_report_the_first_twenty_and_a_count() {
    let joint =
        "  - type: revolute\n    alpha: 0\n    a: 0\n    d: 0.3\n    theta: 0\n    link:\n      \
                 mass: -2.0\n      com: [0, 0, 0.1]\n      inertia: {xx: 0.1, yy: 0.1, zz: 0.05}\n";
    let text = format!(
        "name: many\nconvention: modified\njoints:\n{}",
        joint.repeat(250)
    );
    let lines = problems(&text);
    assert_eq!(lines.len(), 21);
    assert_eq!(
        lines[0],
        "hostile.yaml:10:13: joints[0].link.mass: mass must be >= 0 kg, found -2"
    );
    assert_eq!(
        lines[20],
        "hostile.yaml: and 230 more problems (the first 20 are listed)"
    );
    // Lines are looked up within a budget of parser passes; those beyond keep their key path.
    assert!(lines[19].contains("joints[19].link.mass"), "{}", lines[19]);
}

#[test]
fn duplicate_keys_and_tags_are_still_refused() {
    let twice = PENDULUM.replace("name: pendulum", "name: pendulum\nname: again");
    assert!(
        problems(&twice)[0].contains("the key `name` appears twice"),
        "{:?}",
        problems(&twice)
    );
    let tagged = PENDULUM.replace("name: pendulum", "name: !custom pendulum");
    assert!(problems(&tagged)[0].contains("YAML tags are not supported"));
}

#[test]
fn more_joints_than_supported_is_a_clear_error() {
    let joint = "  - {type: revolute, alpha: 0, a: 0.1, d: 0, theta: 0, link: {mass: 1, com: [0, 0, 0], inertia: {xx: 0.1, yy: 0.1, zz: 0.1}}}\n";
    let text = format!(
        "name: snake\nconvention: modified\njoints:\n{}",
        joint.repeat(257)
    );
    let lines = problems(&text);
    assert_eq!(
        lines,
        ["hostile.yaml:4:3: joints: 257 joints: the largest robot supported has 256 (its generated code is tested to build, debug builds included)"]
    );
    let text = format!(
        "name: snake\nconvention: modified\njoints:\n{}",
        joint.repeat(256)
    );
    assert_eq!(Robot::parse("snake.yaml", &text).unwrap().dof(), 256);
}

#[test]
fn a_file_on_disk_over_a_mebibyte_is_refused_by_its_size() {
    let path = std::env::temp_dir().join(format!("dh-model-large-{}.yaml", std::process::id()));
    std::fs::write(&path, format!("{PENDULUM}#{}\n", "x".repeat(1 << 20))).unwrap();
    let error = Robot::from_path(&path).unwrap_err();
    std::fs::remove_file(&path).unwrap();
    let size = PENDULUM.len() + (1 << 20) + 2;
    assert_eq!(
        error.problems[0].message,
        format!("the file is {size} bytes; robot files may be at most 1048576 bytes (1 MiB)")
    );
}

#[cfg(unix)]
#[test]
fn devices_and_fifos_are_refused_before_they_are_read() {
    // Both had their size read as 0: /dev/zero was read until memory ran out, a FIFO hung.
    let zero = Robot::from_path("/dev/zero").unwrap_err();
    assert_eq!(
        zero.to_string(),
        "/dev/zero: cannot read the robot file: it is a character device, not a regular file"
    );
    let fifo = std::env::temp_dir().join(format!("dh-model-fifo-{}.urdf", std::process::id()));
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let error = Robot::from_path(&fifo).unwrap_err();
    std::fs::remove_file(&fifo).unwrap();
    assert_eq!(
        error.problems[0].message,
        "cannot read the robot file: it is a FIFO, not a regular file"
    );
}

/// A URDF of one revolute joint and then `fixed` fixed links in a row, each link and joint on
/// its own line, or all of it on one line.
fn long_urdf(fixed: usize, separator: &str) -> String {
    let mut parts = vec![
        "<robot name=\"long\">".to_owned(),
        "<link name=\"base\"/>".to_owned(),
        "<joint name=\"j0\" type=\"revolute\"><parent link=\"base\"/><child link=\"f0\"/><axis xyz=\"0 0 1\"/></joint>".to_owned(),
        "<link name=\"f0\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link>".to_owned(),
    ];
    for i in 1..=fixed {
        parts.push(format!("<link name=\"f{i}\"/>"));
        parts.push(format!(
            "<joint name=\"x{i}\" type=\"fixed\"><parent link=\"f{}\"/><child link=\"f{i}\"/></joint>",
            i - 1
        ));
    }
    parts.push("</robot>".to_owned());
    parts.join(separator)
}

#[test]
fn ten_thousand_fixed_links_merge_into_one_body() {
    // Each element's place in the file was found by a scan from the start (43 s in `dh
    // check`); the walk from each link up to the root was quadratic too. Timed in
    // docs/urdf.md.
    for separator in ["\n", ""] {
        let text = long_urdf(9_900, separator);
        assert!(text.len() < 1 << 20, "{} bytes", text.len());
        let conversion = parse_urdf("long.urdf", &text, &UrdfOptions::default()).unwrap();
        assert_eq!(conversion.robot.dof(), 1);
        assert_eq!(conversion.bodies[1].len(), 9_901);
        assert_eq!(conversion.bodies[1][9_900], "f9900");
        assert_eq!(conversion.robot.total_mass(), 1.0);
    }
    // A problem at the end is placed exactly, on one line of a megabyte as well.
    let text = long_urdf(9_900, "").replace("<child link=\"f9900\"/>", "<child link=\"nowhere\"/>");
    let error = parse_urdf("long.urdf", &text, &UrdfOptions::default()).unwrap_err();
    let joint = text.find("<joint name=\"x9900\"").unwrap();
    assert_eq!(
        error.lines()[0],
        format!(
            "long.urdf:1:{}: <joint name=\"x9900\">: its child `nowhere` is no <link> of the file",
            joint + 1
        )
    );
}

#[test]
fn an_element_with_thousands_of_attributes_is_refused_before_parsing() {
    // roxmltree compares each attribute with the element's others: 65 000 took seconds.
    let wide = |count: usize| {
        let attributes: Vec<String> = (0..count).map(|i| format!("a{i}=\"0\"")).collect();
        long_urdf(0, "\n").replace(
            "<link name=\"base\"/>",
            &format!("<link name=\"base\" {}/>", attributes.join(" ")),
        )
    };
    let error = parse_urdf("wide.urdf", &wide(65_000), &UrdfOptions::default()).unwrap_err();
    assert_eq!(
        error.to_string(),
        "wide.urdf:2:1: an element with 65001 attributes; at most 256 are read (a URDF element has a few)"
    );
    // `=` in quoted values and comments is not counted.
    let quoted = wide(200).replace(
        "<robot name=\"long\">",
        &format!("<robot name=\"long\"><!-- {} -->", "=".repeat(1000)),
    );
    let quoted = quoted.replace("a0=\"0\"", &format!("a0=\"{}\"", "=".repeat(1000)));
    assert!(parse_urdf("wide.urdf", &quoted, &UrdfOptions::default()).is_ok());
}
