//! The `dh` binary as a user runs it.

use dh_model::urdf::{parse_urdf, JointPosition, UrdfOptions};
use dh_model::{reference, Chain, Robot};
use rand::{Rng, SeedableRng};
use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

fn dh(args: &[&str]) -> (bool, String, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_dh"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap();
    (
        output.status.success(),
        String::from_utf8(output.stdout).unwrap(),
        String::from_utf8(output.stderr).unwrap(),
    )
}

/// The largest difference between two robots' base wrenches and joint torques over random
/// states, relative to each quantity's largest magnitude.
fn largest_difference(a: &Robot, b: &Robot) -> f64 {
    let (ca, cb) = (Chain::new(a), Chain::new(b));
    let n = a.dof();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
    let mut worst = 0.0f64;
    for _ in 0..100 {
        let mut state = || -> Vec<f64> { (0..n).map(|_| rng.random_range(-2.0..2.0)).collect() };
        let (q, qd, qdd) = (state(), state(), state());
        let (x, y) = (reference(&ca, &q, &qd, &qdd), reference(&cb, &q, &qd, &qdd));
        let groups = [
            (x.force.as_slice().to_vec(), y.force.as_slice().to_vec()),
            (x.moment.as_slice().to_vec(), y.moment.as_slice().to_vec()),
            (x.joint_torques.clone(), y.joint_torques.clone()),
        ];
        for (u, v) in groups {
            let scale = v.iter().fold(1e-9f64, |m, e| m.max(e.abs()));
            for (p, r) in u.iter().zip(&v) {
                worst = worst.max((p - r).abs() / scale);
            }
        }
    }
    worst
}

#[test]
fn converted_files_compute_the_urdfs_numbers() {
    let cases: [(&str, &[&str], UrdfOptions); 3] = [
        (
            "validation/urdf/ur_description/ur5_robot.urdf",
            &["--tip", "tool0"],
            UrdfOptions {
                tip: Some("tool0".into()),
                ..UrdfOptions::default()
            },
        ),
        (
            "validation/urdf/synthetic/skew_chain.urdf",
            &[],
            UrdfOptions::default(),
        ),
        (
            "validation/urdf/panda_description/panda.urdf",
            &[
                "--tip",
                "panda_hand",
                "--lock",
                "panda_finger_joint1=0",
                "--lock",
                "panda_finger_joint2=0.02",
            ],
            UrdfOptions {
                tip: Some("panda_hand".into()),
                locked: vec![
                    ("panda_finger_joint1".into(), JointPosition::ZERO),
                    (
                        "panda_finger_joint2".into(),
                        JointPosition {
                            radians: 0.02,
                            metres: 0.02,
                        },
                    ),
                ],
                ..UrdfOptions::default()
            },
        ),
    ];
    for (urdf, extra, options) in cases {
        let mut args = vec!["convert", urdf];
        args.extend(extra);
        let (ok, yaml, errors) = dh(&args);
        assert!(ok, "{errors}");
        assert!(yaml.starts_with(&format!("# Converted by `dh convert` from the URDF {urdf}")));
        let written = Robot::parse("converted.yaml", &yaml).unwrap_or_else(|e| panic!("{e}"));
        let text = std::fs::read_to_string(root().join(urdf)).unwrap();
        let direct = parse_urdf(urdf, &text, &options).unwrap().robot;
        let worst = largest_difference(&written, &direct);
        assert!(worst <= 1e-12, "{urdf}: {worst:e}");
    }
}

/// The converted UR5 that `tests/urdf.rs` compiles is what `dh convert` writes today.
#[test]
fn committed_conversion_is_current() {
    let (ok, yaml, errors) = dh(&[
        "convert",
        "validation/urdf/ur_description/ur5_robot.urdf",
        "--tip",
        "tool0",
        "--name",
        "ur5_converted",
    ]);
    assert!(ok, "{errors}");
    let committed =
        std::fs::read_to_string(root().join("tests/urdf_robots/ur5_converted.yaml")).unwrap();
    assert!(
        committed == yaml,
        "tests/urdf_robots/ur5_converted.yaml is out of date: regenerate it with the command in tests/urdf.rs"
    );
}

#[test]
fn check_summarises_and_expand_prints_code() {
    let (ok, text, _) = dh(&["check", "robots/kuka_kr1000.yaml"]);
    assert!(ok);
    assert!(text.starts_with("kuka_kr1000_titan (type `KukaKr1000Titan`): 6 joints"));
    assert!(text.contains("base_wrench_and_joint_torques"));
    assert!(text.contains("205 multiplications"), "{text}");
    let (ok, text, _) = dh(&["expand", "validation/urdf/ur_description/ur5_robot.urdf"]);
    assert!(ok);
    assert!(
        text.contains("pub struct Ur5;"),
        "{}",
        &text[..400.min(text.len())]
    );
}

#[test]
fn bad_inputs_are_errors_with_file_and_line() {
    let (ok, _, errors) = dh(&["check", "tests/ui/robots/urdf_zero_axis.urdf"]);
    assert!(!ok);
    assert!(
        errors.starts_with("tests/ui/robots/urdf_zero_axis.urdf:8:5: "),
        "{errors}"
    );
    let (ok, _, errors) = dh(&["check", "tests/ui/robots/negative_mass.yaml"]);
    assert!(!ok);
    assert!(
        errors.starts_with("tests/ui/robots/negative_mass.yaml:10:13: "),
        "{errors}"
    );
    let (ok, _, errors) = dh(&["convert", "robots/kuka_kr1000.yaml"]);
    assert!(!ok);
    assert!(errors.contains("not a `.urdf` file"), "{errors}");
    let (ok, _, errors) = dh(&[
        "convert",
        "validation/urdf/ur_description/ur5_robot.urdf",
        "--lock",
        "elbow_joint",
    ]);
    assert!(!ok);
    assert!(errors.contains("expected JOINT=POSITION"), "{errors}");
    let (ok, _, errors) = dh(&["check", "no/such/robot.yaml"]);
    assert!(!ok);
    assert!(errors.contains("no/such/robot.yaml"), "{errors}");
}
