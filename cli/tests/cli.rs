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
fn check_and_expand_take_a_urdfs_tip_and_locks() {
    let panda = "validation/urdf/panda_description/panda.urdf";
    // The fingers' mimic joint: the message says which option locks it.
    let (ok, _, error) = dh(&["check", panda]);
    assert!(!ok);
    assert!(error.contains("panda.urdf:342:5:"), "{error}");
    assert!(error.contains("with `--lock JOINT=POSITION`"), "{error}");
    let fingers = [
        "--lock",
        "panda_finger_joint1=0",
        "--lock",
        "panda_finger_joint2=0",
    ];
    let (ok, text, error) = dh(&[&["check", panda][..], &fingers].concat());
    assert!(ok, "{error}");
    assert!(text.starts_with("panda (type `Panda`): 7 joints"), "{text}");
    let (ok, text, error) = dh(&[&["expand", panda, "--tip", "panda_hand"][..], &fingers].concat());
    assert!(ok, "{error}");
    assert!(
        text.contains("chain from `panda_link0` to `panda_hand`"),
        "{error}"
    );
    // A robot file says these itself.
    let (ok, _, error) = dh(&["check", "robots/kuka_kr1000.yaml", "--tip", "link6"]);
    assert!(!ok);
    assert!(
        error.contains("--tip, --lock and --name are for URDFs"),
        "{error}"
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

#[cfg(unix)]
#[test]
fn devices_and_fifos_are_refused_unread() {
    let (ok, _, errors) = dh(&["check", "/dev/zero"]);
    assert!(!ok);
    assert_eq!(
        errors.trim_end(),
        "/dev/zero: cannot read the robot file: it is a character device, not a regular file"
    );
    let fifo = std::env::temp_dir().join(format!("dh-cli-fifo-{}.csv", std::process::id()));
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let shown = fifo.to_str().unwrap();
    let (ok, _, errors) = dh(&["payload", "robots/kuka_kr1000.yaml", shown]);
    std::fs::remove_file(&fifo).unwrap();
    assert!(!ok);
    assert_eq!(
        errors.trim_end(),
        format!("{shown}: cannot read the log: it is a FIFO, not a regular file")
    );
}

#[test]
fn a_row_no_robot_logs_is_refused_by_dh_payload_as_by_dh_identify() {
    // It printed a payload of about 1e300 kg.
    let log = std::env::temp_dir().join(format!("dh-cli-huge-{}.csv", std::process::id()));
    let mut text = String::from("t,q1,q2,q3,q4,q5,q6,fx,fy,fz,mx,my,mz\n");
    for k in 0..50 {
        let fx = if k == 20 { "1e300" } else { "0" };
        text += &format!(
            "{},0.1,-0.5,0.8,0,0.6,0,{fx},0,-40000,0,0,0\n",
            k as f64 * 0.01
        );
    }
    std::fs::write(&log, text).unwrap();
    let shown = log.to_str().unwrap();
    let (ok, _, errors) = dh(&["payload", "robots/kuka_kr1000.yaml", shown]);
    std::fs::remove_file(&log).unwrap();
    assert!(!ok);
    assert_eq!(
        errors.trim_end(),
        format!("{shown}:22: fx = 1e300 is beyond the plausibility limit 1e10")
    );
}

#[test]
fn dh_convert_advises_its_own_option_and_dh_excite_names_its_defaults() {
    let (ok, _, errors) = dh(&[
        "convert",
        "validation/urdf/ur_description/ur5_robot.urdf",
        "--tip",
        "wrist_2_link",
    ]);
    assert!(!ok);
    assert!(
        errors.trim_end().ends_with(
            "joint `wrist_3_joint` moves but lies off the chain from `world` to the tip `wrist_2_link`; the base sensor carries every link, so lock it with `--lock JOINT=POSITION`"
        ),
        "{errors}"
    );
    let out = std::env::temp_dir().join(format!("dh-cli-defaults-{}.csv", std::process::id()));
    let (ok, report, errors) = dh(&[
        "excite",
        "validation/urdf/ur_description/ur5_robot.urdf",
        "--seconds",
        "1",
        "--candidates",
        "4",
        "--out",
        out.to_str().unwrap(),
    ]);
    std::fs::remove_file(&out).unwrap();
    assert!(ok, "{errors}");
    assert!(
        report.contains("(defaults for acceleration: the file gives none)"),
        "{report}"
    );
}

/// Writes a log of the KUKA following `trajectory` (dh excite's CSV), read by a sensor with an
/// offset and 2 N noise, optionally carrying a payload; the robot is `truth`.
fn write_log(truth: &Robot, trajectory: &str, payload: Option<&dh_core::Payload>, path: &Path) {
    use rand_distr::{Distribution, Normal};
    let chain = Chain::new(truth);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let noise = Normal::new(0.0, 2.0).unwrap();
    // q, qd and qdd logged (the robot's controller knows them): estimating qdd of a 1000 kg
    // robot from q at 100 Hz would cost more than the sensor's noise.
    let mut out = String::from("t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6,fx,fy,fz,mx,my,mz\n");
    for line in trajectory.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (q, qd, qdd) = (&v[1..7], &v[7..13], &v[13..19]);
        let w = match payload {
            Some(p) => dh_model::reference_with_payload(&chain, q, qd, qdd, &p.parameters()),
            None => reference(&chain, q, qd, qdd),
        };
        let offset = [5.0, -3.0, 20.0, 1.0, 2.0, -1.0];
        let reading: Vec<String> = w
            .force
            .iter()
            .chain(w.moment.iter())
            .zip(offset)
            .map(|(x, o)| (x + o + noise.sample(&mut rng)).to_string())
            .collect();
        let state: Vec<String> = v[1..19].iter().map(|x| x.to_string()).collect();
        out += &format!("{},{},{}\n", v[0], state.join(","), reading.join(","));
    }
    std::fs::write(path, out).unwrap();
}

/// A log of `truth`'s joint torques along `trajectory` (t, q, qd, qdd): the recursion plus
/// `truth`'s drives, optionally carrying a payload, with 2 N*m of noise.
fn write_torque_log(
    truth: &Robot,
    trajectory: &str,
    payload: Option<&dh_core::Payload>,
    path: &Path,
) {
    use rand_distr::{Distribution, Normal};
    let chain = Chain::new(truth);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let noise = Normal::new(0.0, 2.0).unwrap();
    let mut out = String::from("t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6,tau1,tau2,tau3,tau4,tau5,tau6\n");
    for line in trajectory.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (q, qd, qdd) = (&v[1..7], &v[7..13], &v[13..19]);
        let links = match payload {
            Some(p) => {
                dh_model::reference_with_payload(&chain, q, qd, qdd, &p.parameters()).joint_torques
            }
            None => reference(&chain, q, qd, qdd).joint_torques,
        };
        let tau: Vec<String> = (0..6)
            .map(|i| {
                let drive = dh_model::drive::drive_torque(&truth.joints[i].drive, &qd[i], &qdd[i]);
                (links[i] + drive + noise.sample(&mut rng)).to_string()
            })
            .collect();
        let state: Vec<String> = v[1..19].iter().map(|x| x.to_string()).collect();
        out += &format!("{},{},{}\n", v[0], state.join(","), tau.join(","));
    }
    std::fs::write(path, out).unwrap();
}

/// A sensor log and a torque log of the same rows as one log with both (the torque log's
/// columns after the state's nineteen).
fn joined(sensor: &str, torques: &str) -> String {
    sensor
        .lines()
        .zip(torques.lines())
        .map(|(a, b)| {
            let tau: Vec<&str> = b.split(',').skip(19).collect();
            format!("{a},{}\n", tau.join(","))
        })
        .collect()
}

#[test]
fn a_joint_locked_twice_is_an_error_naming_both() {
    let (ok, _, errors) = dh(&[
        "convert",
        "validation/urdf/ur_description/ur5_robot.urdf",
        "--lock",
        "wrist_3_joint=0",
        "--lock",
        "wrist_3_joint=1",
    ]);
    assert!(!ok);
    assert!(
        errors.contains("--lock wrist_3_joint is given 2 times (--lock wrist_3_joint=0, --lock wrist_3_joint=1)"),
        "{errors}"
    );
}

#[test]
fn outputs_too_long_or_over_an_input_are_refused_before_any_work() {
    let out = std::env::temp_dir().join(format!("dh-cli-long-{}.csv", std::process::id()));
    let (ok, _, errors) = dh(&[
        "excite",
        "robots/kuka_kr1000.yaml",
        "--seconds",
        "1e300",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(errors.contains("--seconds 1e300 at --rate"), "{errors}");
    assert!(errors.contains("rows; at most 1e7 are written"), "{errors}");
    assert!(!out.exists(), "nothing is written");
    let (ok, _, errors) = dh(&[
        "excite",
        "robots/kuka_kr1000.yaml",
        "--seconds",
        "1",
        "--out",
        "robots/kuka_kr1000.yaml",
    ]);
    assert!(!ok);
    assert!(
        errors.contains("--out robots/kuka_kr1000.yaml is the input"),
        "{errors}"
    );
}

/// The figure and the best random candidate's from the report line starting with `label`.
fn figures(report: &str, label: &str) -> (f64, f64) {
    let line = report
        .lines()
        .find_map(|l| l.trim_start().strip_prefix(label))
        .unwrap_or_else(|| panic!("no `{label}` in {report}"));
    let (value, first) = line.split_once(" (best random candidate ").unwrap();
    (
        value.parse().unwrap(),
        first.trim_end_matches(')').parse().unwrap(),
    )
}

#[test]
fn excite_by_either_criterion_reports_both_figures() {
    let out = std::env::temp_dir().join(format!("dh-cli-criterion-{}.csv", std::process::id()));
    let excite = |criterion: &str| {
        dh(&[
            "excite",
            "robots/kuka_kr1000.yaml",
            "--seconds",
            "2",
            "--rate",
            "10",
            "--candidates",
            "4",
            "--criterion",
            criterion,
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let condition = "condition number (columns scaled): ";
    let log_det = "log-determinant of the information per state / P (unscaled, SI): ";
    let (ok, by_condition, errors) = excite("condition");
    assert!(ok, "{errors}");
    assert!(
        by_condition.contains("optimised for the condition number (--criterion condition)"),
        "{by_condition}"
    );
    let (ok, d_optimal, errors) = excite("d-optimal");
    assert!(ok, "{errors}");
    assert!(
        d_optimal.contains("optimised for the log-determinant (--criterion d-optimal)"),
        "{d_optimal}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap().lines().count(), 22);
    let (number, first_number) = figures(&d_optimal, condition);
    assert!(
        number.is_finite() && number >= 1.0 && first_number >= 1.0,
        "{d_optimal}"
    );
    // Both draw the same random candidates; each keeps the best by its own figure.
    let (value, first_value) = figures(&d_optimal, log_det);
    let (other_value, other_first_value) = figures(&by_condition, log_det);
    assert!(value.is_finite() && value >= first_value, "{d_optimal}");
    assert!(
        first_value >= other_first_value,
        "{d_optimal}{by_condition}"
    );
    assert!(other_value.is_finite());
    assert!(figures(&by_condition, condition).1 <= first_number);
    std::fs::remove_file(&out).unwrap();
    let (ok, _, errors) = excite("bogus");
    assert!(!ok);
    assert!(
        errors.contains("invalid value 'bogus' for '--criterion <CRITERION>'")
            && errors.contains("[possible values: condition, d-optimal]"),
        "{errors}"
    );
    assert!(!out.exists(), "nothing is written");
}

#[test]
fn excite_identify_and_payload_from_logs() {
    let dir = std::env::temp_dir().join(format!("dh-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let trajectory = dir.join("traj.csv");
    let (ok, report, errors) = dh(&[
        "excite",
        "robots/kuka_kr1000.yaml",
        "--seconds",
        "30",
        "--rate",
        "50",
        "--candidates",
        "6",
        "--out",
        trajectory.to_str().unwrap(),
    ]);
    assert!(ok, "{errors}");
    assert!(
        report.contains("condition number (columns scaled): "),
        "{report}"
    );
    let file = Robot::from_path(root().join("robots/kuka_kr1000.yaml")).unwrap();
    // The real robot: every link 3 % heavier than the file says.
    let mut truth = file.clone();
    for (i, joint) in truth.joints.iter_mut().enumerate() {
        joint.link.mass *= 1.03;
        // Drives for the torque log (the sensor's log does not see them).
        joint.drive = dh_model::Drive {
            armature: 2.0 + i as f64,
            friction: dh_model::Friction {
                viscous: 20.0,
                coulomb: 30.0 + 5.0 * i as f64,
                offset: 1.5,
                smoothing: 0.05,
            },
        };
    }
    let log = dir.join("log.csv");
    let text = std::fs::read_to_string(&trajectory).unwrap();
    write_log(&truth, &text, None, &log);
    let identified = dir.join("identified.yaml");
    let (ok, report, errors) = dh(&[
        "identify",
        "robots/kuka_kr1000.yaml",
        log.to_str().unwrap(),
        "--out",
        identified.to_str().unwrap(),
        "--sigma",
        "2",
        "--total-mass",
        &truth.total_mass().to_string(),
        "--plots",
        dir.join("figures").to_str().unwrap(),
    ]);
    assert!(ok, "{errors}");
    // The figures: the held-out residuals of both models per axis, and the RMS per axis.
    // and each base parameter's change with its standard deviation.
    for (name, legend) in [
        (
            "identification_residuals",
            ["identified model", "file model"],
        ),
        ("identification_rms", ["least squares", "file model"]),
        (
            "identification_base_parameters",
            ["least squares", "held (confounded"],
        ),
    ] {
        let svg = std::fs::read_to_string(dir.join("figures").join(format!("{name}.svg"))).unwrap();
        assert!(legend.iter().all(|l| svg.contains(l)), "{name}");
        assert!(
            dir.join("figures")
                .join(format!("{name}.png"))
                .metadata()
                .unwrap()
                .len()
                > 1000
        );
    }
    assert!(report.contains("Figures: "), "{report}");
    // What the reader found in the log: even steps, no repeated rows, q in full.
    assert!(
        report.contains("Log: time steps 20.000 ms to 20.000 ms (median 20.000 ms); 0 repeated rows; q written with 1"),
        "{report}"
    );
    let after = report
        .lines()
        .find(|l| l.contains("held out, identified"))
        .unwrap();
    let values: Vec<f64> = after
        .split_whitespace()
        .skip(3)
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(values.iter().all(|&v| v < 1.2 * 2.0), "{report}");
    assert!(report.contains("Not identifiable"), "{report}");
    // The base cannot weigh the robot (its weight reads as an Fz offset): the report says so,
    // and the declared total mass is what the identified file has.
    assert!(
        report.contains("the total mass (M0 + M1 + M2 + M3 + M4 + M5 + M6) and the Fz offset: only their sum is seen"),
        "{report}"
    );
    // The identified file is a robot file dh (and so dh_robot!) reads.
    let again = Robot::from_path(&identified).unwrap();
    assert!((again.total_mass() - truth.total_mass()).abs() < 1e-9 * truth.total_mass());
    // A payload of 400 kg, 0.2 m out along z of {N}.
    let payload =
        dh_core::Payload::new(400.0, [0.0, 0.05, 0.2], [20.0, 20.0, 10.0, 0.0, 0.0, 0.0]).unwrap();
    let carrying = dir.join("carrying.csv");
    write_log(&file, &text, Some(&payload), &carrying);
    let (ok, report, errors) = dh(&[
        "payload",
        "robots/kuka_kr1000.yaml",
        carrying.to_str().unwrap(),
    ]);
    assert!(ok, "{errors}");
    let mass_line = report.lines().find(|l| l.starts_with("Mass ")).unwrap();
    let mass: f64 = mass_line
        .split_whitespace()
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!((mass - 400.0).abs() < 0.5, "{report}");
    assert!(report.starts_with("Log: time steps 20.000 ms"), "{report}");
    // A log of the joint torques alone: `dh identify` fits the links and the drives and
    // writes a robot file with `drive:` that reads back.
    let torques = dir.join("torques.csv");
    write_torque_log(&truth, &text, None, &torques);
    let from_torques = dir.join("from_torques.yaml");
    let (ok, report, errors) = dh(&[
        "identify",
        "robots/kuka_kr1000.yaml",
        torques.to_str().unwrap(),
        "--out",
        from_torques.to_str().unwrap(),
    ]);
    assert!(ok, "{errors}");
    assert!(
        report.contains("Fitted: the joint torques tau1..tau6"),
        "{report}"
    );
    let held_out = report
        .lines()
        .find(|l| l.contains("held out, identified"))
        .unwrap();
    let rms: Vec<f64> = held_out
        .split_whitespace()
        .skip(3)
        .map(|v| v.parse().unwrap())
        .collect();
    // The torque noise is 2 N*m: the identified model predicts the held-out end to about it.
    assert!(rms.len() == 6 && rms.iter().all(|&r| r < 2.6), "{report}");
    let written = std::fs::read_to_string(&from_torques).unwrap();
    assert!(written.contains("drive:"), "{written}");
    let back = Robot::from_path(&from_torques).unwrap();
    for (joint, true_joint) in back.joints.iter().zip(&truth.joints) {
        let (c, t) = (
            joint.drive.friction.coulomb,
            true_joint.drive.friction.coulomb,
        );
        assert!((c - t).abs() < 0.2 * t, "{c} vs {t}\n{report}");
    }
    let (ok, _, errors) = dh(&["check", from_torques.to_str().unwrap()]);
    assert!(ok, "{errors}");
    // A log with both the sensor and the torques: one fit of both, by default.
    let both = dir.join("both.csv");
    let logged = std::fs::read_to_string(&log).unwrap();
    let torque_text = std::fs::read_to_string(&torques).unwrap();
    std::fs::write(&both, joined(&logged, &torque_text)).unwrap();
    let from_both = dir.join("from_both.yaml");
    let (ok, report, errors) = dh(&[
        "identify",
        "robots/kuka_kr1000.yaml",
        both.to_str().unwrap(),
        "--out",
        from_both.to_str().unwrap(),
    ]);
    assert!(ok, "{errors}");
    assert!(
        report.contains("Fitted: the sensor's fx..mz and the joint torques tau1..tau6 together"),
        "{report}"
    );
    // Held out, both channels at about their noise (2 N and 2 N*m): the first table's
    // held-out row is the sensor's, the second's the joints'.
    let held_out: Vec<Vec<f64>> = report
        .lines()
        .filter(|l| l.contains("held out, identified"))
        .map(|l| {
            l.split_whitespace()
                .skip(3)
                .map(|v| v.parse().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(held_out.len(), 2, "{report}");
    for rms in &held_out {
        assert!(rms.len() == 6 && rms.iter().all(|&r| r < 2.6), "{report}");
    }
    // The base separates the first joint's armature from its link's ZZ, which the torques
    // alone see only together.
    let only_both = report
        .lines()
        .find(|l| l.starts_with("Identified only with both"))
        .unwrap();
    assert!(only_both.contains("armature1"), "{report}");
    let (ok, _, errors) = dh(&["check", from_both.to_str().unwrap()]);
    assert!(ok, "{errors}");
    assert!(std::fs::read_to_string(&from_both)
        .unwrap()
        .contains("drive:"));
    // Either source alone, on request; a source the log lacks is named.
    let (ok, report, errors) = dh(&[
        "identify",
        "robots/kuka_kr1000.yaml",
        both.to_str().unwrap(),
        "--out",
        from_both.to_str().unwrap(),
        "--from",
        "torques",
    ]);
    assert!(ok, "{errors}");
    assert!(report.contains("Fitted: the joint torques tau1..tau6 (links and drives)"));
    let (ok, _, errors) = dh(&[
        "identify",
        "robots/kuka_kr1000.yaml",
        log.to_str().unwrap(),
        "--out",
        from_both.to_str().unwrap(),
        "--from",
        "both",
    ]);
    assert!(!ok);
    assert!(
        errors.contains("log.csv: --from both needs the joint torques tau1..tau6"),
        "{errors}"
    );
    let (ok, _, errors) = dh(&[
        "identify",
        "robots/kuka_kr1000.yaml",
        log.to_str().unwrap(),
        "--out",
        from_both.to_str().unwrap(),
        "--sigma-torques",
        "2",
    ]);
    assert!(!ok);
    assert!(
        errors.contains("--sigma-torques is for a fit of the joint torques"),
        "{errors}"
    );
    // A bad row of the combined log names its line.
    let broken = std::fs::read_to_string(&both)
        .unwrap()
        .replacen("\n0.1,", "\n0.1,nan,", 1);
    std::fs::write(&both, broken).unwrap();
    let (ok, _, errors) = dh(&[
        "identify",
        "robots/kuka_kr1000.yaml",
        both.to_str().unwrap(),
        "--out",
        from_both.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(errors.contains("both.csv:7: "), "{errors}");
    // A payload from the joint torques, and from both: the file knows the robot's drives
    // (what the file's model leaves of the torques is the payload).
    let mut with_drives = file.clone();
    for (joint, true_joint) in with_drives.joints.iter_mut().zip(&truth.joints) {
        joint.drive = true_joint.drive;
    }
    let driven = dir.join("kuka_with_drives.yaml");
    std::fs::write(
        &driven,
        dh_model::robot_file::to_yaml(&with_drives, "kuka_with_drives", "test"),
    )
    .unwrap();
    let carrying_torques = dir.join("carrying_torques.csv");
    write_torque_log(&with_drives, &text, Some(&payload), &carrying_torques);
    let carrying_sensor = dir.join("carrying_sensor.csv");
    write_log(&with_drives, &text, Some(&payload), &carrying_sensor);
    let carrying_both = dir.join("carrying_both.csv");
    std::fs::write(
        &carrying_both,
        joined(
            &std::fs::read_to_string(&carrying_sensor).unwrap(),
            &std::fs::read_to_string(&carrying_torques).unwrap(),
        ),
    )
    .unwrap();
    let payload_of = |log: &Path, from: Option<&str>| -> (String, f64, [f64; 3]) {
        let mut args = vec!["payload", driven.to_str().unwrap(), log.to_str().unwrap()];
        if let Some(from) = from {
            args.extend(["--from", from]);
        }
        let (ok, report, errors) = dh(&args);
        assert!(ok, "{errors}");
        let line = report.lines().find(|l| l.starts_with("Mass ")).unwrap();
        let mass: f64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
        let inside = &line[line.find('[').unwrap() + 1..line.find(']').unwrap()];
        let com: Vec<f64> = inside.split(", ").map(|v| v.parse().unwrap()).collect();
        (report, mass, [com[0], com[1], com[2]])
    };
    for (log, from, fitted) in [
        (
            &carrying_torques,
            None,
            Some("Fitted: the joint torques tau1..tau6"),
        ),
        (
            &carrying_both,
            None,
            Some("Fitted: the sensor's fx..mz and the joint torques"),
        ),
        (&carrying_both, Some("sensor"), None),
    ] {
        let (report, mass, com) = payload_of(log, from);
        assert!((mass - 400.0).abs() < 0.5, "{report}");
        for (c, t) in com.iter().zip([0.0, 0.05, 0.2]) {
            assert!((c - t).abs() < 0.005, "{report}");
        }
        match fitted {
            Some(line) => {
                assert!(report.contains(line), "{report}");
                assert!(
                    report.contains("Not identifiable from these channels (no reading sees them; the prior keeps them near none): none"),
                    "{report}"
                );
            }
            None => assert!(!report.contains("Fitted:"), "{report}"),
        }
    }
    // An output over an input is refused, and the input is untouched.
    let before = std::fs::read_to_string(&log).unwrap();
    for over in [log.to_str().unwrap(), "robots/kuka_kr1000.yaml"] {
        let (ok, _, errors) = dh(&[
            "identify",
            "robots/kuka_kr1000.yaml",
            log.to_str().unwrap(),
            "--out",
            over,
        ]);
        assert!(!ok);
        assert!(errors.contains("refusing to write over it"), "{errors}");
    }
    assert_eq!(std::fs::read_to_string(&log).unwrap(), before);
    // A bad row names its line.
    let mut broken = std::fs::read_to_string(&log).unwrap();
    broken = broken.replacen("\n0.1,", "\n0.1,oops,", 1);
    std::fs::write(&log, broken).unwrap();
    let (ok, _, errors) = dh(&[
        "identify",
        "robots/kuka_kr1000.yaml",
        log.to_str().unwrap(),
        "--out",
        identified.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(errors.contains("log.csv:7: "), "{errors}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// README's identification example on the bundled sample log (validation/make_sample_log.py:
/// MuJoCo's Panda off its file, with drives the file lacks, 0.5 N / 0.05 N*m sensor noise and
/// 0.05 N*m torque noise): both sources fitted together, and the identified model leaves the
/// held-out rows at the noise on every axis and joint, where the file's model leaves 2-25 times it.
#[test]
fn the_readme_example_identifies_the_sample_log() {
    let out = std::env::temp_dir().join(format!("dh-sample-{}.yaml", std::process::id()));
    let (ok, text, error) = dh(&[
        "identify",
        "robots/franka_panda.yaml",
        "examples/logs/panda_excitation.csv",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{error}");
    assert!(
        text.contains("Fitted: the sensor's fx..mz and the joint torques"),
        "{text}"
    );
    let held_out = |label: &str, block: &str| -> Vec<f64> {
        let start = text.find(block).expect("the residual table");
        let line = text[start..]
            .lines()
            .find(|l| l.trim_start().starts_with(label))
            .expect("the row");
        line[line.find(label).unwrap() + label.len()..]
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let noise = [0.5, 0.5, 0.5, 0.05, 0.05, 0.05];
    let axes = held_out("held out, identified", "Residual RMS per axis");
    for (rms, sigma) in axes.iter().zip(noise) {
        assert!(*rms < 1.1 * sigma, "{axes:?}");
    }
    let joints = held_out("held out, identified", "Residual RMS per joint");
    assert_eq!(joints.len(), 7);
    assert!(joints.iter().all(|rms| *rms < 0.055), "{joints:?}");
    let file = held_out("held out, file model", "Residual RMS per joint");
    assert!(file.iter().all(|rms| *rms > 0.2), "{file:?}");
    let identified = std::fs::read_to_string(&out).unwrap();
    assert!(dh_model::Robot::parse("identified.yaml", &identified).is_ok());
    let _ = std::fs::remove_file(out);
}
