//! Identification as good as the data allow, and honest about what a base sensor cannot see:
//! held-out errors against plain least squares on the same rows, the weight that reads as an
//! Fz offset, a log that moves one joint only, and a long log of one repeated excitation.

use dh_core::Wrench;
use dh_identification::log::{read_log, DerivativeFilter};
use dh_identification::{
    identify, identify_log, prediction_rms, IdentifyOptions, LogIdentificationConfig, Sample, Seen,
};
use dh_model::urdf::UrdfOptions;
use dh_model::{load_robot, reference, Chain, Robot};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::fmt::Write as _;
use support::{excitation, perturb_link, robot};

mod support;

/// The sensor's noise in the clean log: 0.1 N, 0.01 N*m.
const NOISE: [f64; 6] = [0.1, 0.1, 0.1, 0.01, 0.01, 0.01];
const OFFSET: [f64; 6] = [3.0, -2.0, 40.0, 1.0, 0.5, -0.7];

/// The file's robot off by masses +-5 %, centres of mass +-20 mm, inertias +-20 % (each
/// principal moment of a diagonal tensor scaled apart, kept possible).
fn perturbed(robot: &Robot, seed: u64) -> Robot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut truth = robot.clone();
    for joint in &mut truth.joints {
        perturb_link(&mut joint.link, &mut rng);
    }
    truth
}

/// The wrench `truth` puts on the sensor at a state, with `offset`.
fn reading(chain: &Chain, state: &[Vec<f64>; 3], offset: &[f64; 6]) -> [f64; 6] {
    let w = reference(chain, &state[0], &state[1], &state[2]);
    core::array::from_fn(|a| {
        let v = if a < 3 { w.force[a] } else { w.moment[a - 3] };
        v + offset[a]
    })
}

/// A log as `dh identify` reads it: `t, q, qd, qdd, fx..mz`, the readings with noise.
fn log_text(states: &[[Vec<f64>; 3]], readings: &[[f64; 6]], rate: f64, seed: u64) -> String {
    let n = states[0][0].len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, 1.0).unwrap();
    let mut text = String::from("t");
    for prefix in ["q", "qd", "qdd"] {
        for i in 1..=n {
            let _ = write!(text, ",{prefix}{i}");
        }
    }
    text += ",fx,fy,fz,mx,my,mz\n";
    for (k, (state, w)) in states.iter().zip(readings).enumerate() {
        let noisy = (0..6).map(|a| w[a] + NOISE[a] * normal.sample(&mut rng));
        let values: Vec<String> = std::iter::once(k as f64 / rate)
            .chain(state.iter().flatten().copied())
            .chain(noisy)
            .map(|v| v.to_string())
            .collect();
        text += &values.join(",");
        text.push('\n');
    }
    text
}

fn samples<'a>(
    states: &'a [[Vec<f64>; 3]],
    readings: &'a [[f64; 6]],
) -> impl Iterator<Item = Sample<'a>> + 'a {
    states.iter().zip(readings).map(|(s, w)| Sample {
        q: &s[0],
        qd: &s[1],
        qdd: &s[2],
        wrench: Wrench::from_array(*w),
    })
}

/// Trains on 20 s of one excitation (250 Hz), holds out 8 s of another, both read from CSV
/// text by `dh identify`'s path; returns the held-out errors against the noise-free truth of
/// the identified robot and of plain least squares.
fn held_out_errors(file: &Robot, truth: &Robot, offset: &[f64; 6], seed: u64) -> [[f64; 6]; 2] {
    let rate = 250.0;
    let chain = Chain::new(truth);
    let (train, test) = (excitation(file, seed), excitation(file, seed + 100));
    let mut states: Vec<[Vec<f64>; 3]> = (0..5000).map(|k| train.state(k as f64 / rate)).collect();
    states.extend((0..2000).map(|k| test.state(k as f64 / rate)));
    let truths: Vec<[f64; 6]> = states.iter().map(|s| reading(&chain, s, offset)).collect();
    let text = log_text(&states, &truths, rate, seed);
    let n = file.dof();
    let log = read_log("log.csv", &text, n, &DerivativeFilter::default()).unwrap();
    let config = LogIdentificationConfig {
        held_out: 2000.0 / 7000.0,
        ..LogIdentificationConfig::default()
    };
    let result = identify_log(file, &log, &config).unwrap();
    assert_eq!(result.training_rows, 5000);
    let id = &result.identified;
    // The identified file is a robot file: every body physically possible.
    let yaml = dh_model::robot_file::to_yaml(&id.robot, "identified", "test");
    Robot::from_str(&yaml).unwrap();
    let errors = prediction_rms(
        file,
        samples(&states[5000..], &truths[5000..]),
        &[&id.fit(), &id.least_squares],
    )
    .unwrap();
    [errors[0], errors[1]]
}

/// The clean log: on a motion it never saw, the identified file predicts within 1.5x
/// of plain least squares on the same rows and within half the noise, on every axis, for a
/// 6- and a 7-joint arm, with and without an offset.
#[test]
fn clean_logs_are_fitted_as_well_as_least_squares_allow() {
    for (file, seed, offset) in [
        ("kuka_kr1000.yaml", 1, OFFSET),
        ("franka_panda.yaml", 2, [0.0; 6]),
    ] {
        let file_robot = robot(file);
        let truth = perturbed(&file_robot, seed);
        let [identified, least_squares] = held_out_errors(&file_robot, &truth, &offset, seed);
        println!("{file}: identified {identified:.5?}\n  least squares {least_squares:.5?}");
        for a in 0..6 {
            assert!(
                identified[a] <= 1.5 * least_squares[a] && identified[a] <= 0.5 * NOISE[a],
                "{file}, axis {a}: {} vs least squares {} (noise {})",
                identified[a],
                least_squares[a],
                NOISE[a]
            );
        }
    }
}

/// A UR5 carrying 1.5 kg its file does not know, read with and without a +5 N Fz offset: the
/// weight and the offset look alike at the base. The total mass is named as confounded, gets
/// no standard deviation and keeps the file's value (or the declared one); the offset carries
/// the rest, and the two logs' offsets differ by the 5 N.
#[test]
fn the_weight_reads_as_an_fz_offset_and_is_not_invented() {
    let path = format!(
        "{}/../validation/urdf/ur_description/ur5_robot.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    let file = load_robot("ur5", std::path::Path::new(&path), &UrdfOptions::default())
        .unwrap()
        .robot;
    let mut truth = file.clone();
    let last = truth.joints.len() - 1;
    truth.joints[last].link.mass += 1.5;
    let chain = Chain::new(&truth);
    let motion = excitation(&file, 4);
    let states: Vec<[Vec<f64>; 3]> = (0..3000).map(|k| motion.state(k as f64 / 250.0)).collect();
    let fit = |offset: [f64; 6], total_mass: Option<f64>| {
        let readings: Vec<[f64; 6]> = states.iter().map(|s| reading(&chain, s, &offset)).collect();
        let options = IdentifyOptions {
            total_mass,
            ..IdentifyOptions::default()
        };
        identify(&file, samples(&states, &readings), &options).unwrap()
    };
    let mut fz_offset = [0.0; 2];
    for (k, offset) in [[0.0; 6], [0.0, 0.0, 5.0, 0.0, 0.0, 0.0]]
        .into_iter()
        .enumerate()
    {
        let found = fit(offset, None);
        println!(
            "constrained: {:?} mass diff {:e}",
            found.constrained,
            found.robot.total_mass() - file.total_mass()
        );
        assert!((found.robot.total_mass() - file.total_mass()).abs() < 1e-9);
        let total = found
            .base
            .iter()
            .find(|b| b.formula.starts_with("M0 + M1"))
            .unwrap();
        assert_eq!(total.seen, Seen::Confounded { offsets: vec![2] });
        assert_eq!(total.standard_deviation(), None);
        let words = found.confounded();
        assert!(
            words.iter().any(|w| w.starts_with("the total mass (M0 + M1 + M2 + M3 + M4 + M5 + M6) and the Fz offset: only their sum is seen")),
            "{words:?}"
        );
        fz_offset[k] = found.sensor_offset.force.z;
    }
    // The unknown 1.5 kg reads as 1.5 g of offset; the real offset adds its 5 N.
    let weight = 1.5 * dh_model::STANDARD_GRAVITY;
    assert!((fz_offset[0].abs() - weight).abs() < 0.05, "{fz_offset:?}");
    assert!(
        (fz_offset[1] - fz_offset[0] - 5.0).abs() < 0.05,
        "{fz_offset:?}"
    );
    // Weighed, the robot's mass is what it weighs, and the offset is the sensor's own.
    let weighed = fit([0.0, 0.0, 5.0, 0.0, 0.0, 0.0], Some(truth.total_mass()));
    assert!((weighed.robot.total_mass() - truth.total_mass()).abs() < 1e-9);
    assert!(
        (weighed.sensor_offset.force.z - 5.0).abs() < 0.05,
        "{:?}",
        weighed.sensor_offset
    );
}

/// Only joint 1 moves: what that motion identifies gets finite standard deviations, the rest is
/// held at the file's values and listed, and the condition number is the subset's.
#[test]
fn one_moving_joint_identifies_a_subset_and_says_which() {
    let file = robot("kuka_kr1000.yaml");
    let truth = perturbed(&file, 7);
    let chain = Chain::new(&truth);
    let pose = [0.0, -0.8, 0.6, 0.3, 0.5, -0.2];
    let states: Vec<[Vec<f64>; 3]> = (0..3000)
        .map(|k| {
            let t = k as f64 / 250.0;
            let (w1, w2) = (0.9, 2.3);
            let q1 = 1.2 * (w1 * t).sin() + 0.4 * (w2 * t).cos();
            let qd1 = 1.2 * w1 * (w1 * t).cos() - 0.4 * w2 * (w2 * t).sin();
            let qdd1 = -1.2 * w1 * w1 * (w1 * t).sin() - 0.4 * w2 * w2 * (w2 * t).cos();
            let mut q = pose.to_vec();
            q[0] = q1;
            let mut qd = vec![0.0; 6];
            qd[0] = qd1;
            let mut qdd = vec![0.0; 6];
            qdd[0] = qdd1;
            [q, qd, qdd]
        })
        .collect();
    let readings: Vec<[f64; 6]> = states.iter().map(|s| reading(&chain, s, &OFFSET)).collect();
    let found = identify(
        &file,
        samples(&states, &readings),
        &IdentifyOptions::default(),
    )
    .unwrap();
    let identified: Vec<_> = found
        .base
        .iter()
        .filter_map(|b| b.standard_deviation())
        .collect();
    let not_excited = found
        .base
        .iter()
        .filter(|b| b.seen == Seen::NotExcited)
        .count();
    println!(
        "{} identified, {not_excited} not excited, condition {}",
        identified.len(),
        found.condition_number
    );
    assert!(identified.len() >= 4 && not_excited > found.base.len() / 2);
    assert!(identified.iter().all(|sd| sd.is_finite()));
    assert!(found.condition_number.is_finite() && found.condition_number > 1.0);
    assert!(found.weakly_identified().len() < identified.len());
    // What it has seen, it predicts: noise-free, the residual is rounding.
    assert!(
        found.rms_after.iter().all(|&r| r < 1e-6),
        "{:?} least squares {:?}",
        found.rms_after,
        found.rms_least_squares
    );
}

/// Peak resident memory of this process, MB (Linux).
fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// One 10 s excitation at 1 kHz repeated: a 10,000-row log and a long one
/// (`DH_LONG_LOG_ROWS`, default 500,000) identify the same file within the short one's
/// standard deviations, in bounded memory. Release only (`.ci/run`); the closing note runs it
/// at 2 M rows.
#[test]
#[ignore = "long: run in release by .ci/run"]
fn a_long_log_identifies_what_a_short_one_does() {
    let file = robot("kuka_kr1000.yaml");
    let chain = Chain::new(&file);
    let motion = excitation(&file, 3);
    let period: Vec<[Vec<f64>; 3]> = (0..10_000).map(|k| motion.state(k as f64 * 1e-3)).collect();
    let rows: usize = std::env::var("DH_LONG_LOG_ROWS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(500_000);
    let normal = Normal::new(0.0, 1.0).unwrap();
    let noisy = |seed: u64, count: usize| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let period = &period;
        let chain = &chain;
        (0..count).map(move |k| {
            let state = &period[k % period.len()];
            let w = reading(chain, state, &[0.0; 6]);
            Sample {
                q: &state[0],
                qd: &state[1],
                qdd: &state[2],
                wrench: Wrench::from_array(core::array::from_fn(|a| {
                    w[a] + NOISE[a] * normal.sample(&mut rng)
                })),
            }
        })
    };
    let options = IdentifyOptions::default();
    let short = identify(&file, noisy(1, 10_000), &options).unwrap();
    let start = std::time::Instant::now();
    let long = identify(&file, noisy(2, rows), &options).unwrap();
    let seconds = start.elapsed().as_secs_f64();
    let memory = peak_memory_mb();
    println!(
        "{rows} rows: {seconds:.1} s ({:.1} s per million), peak memory {memory:?} MB",
        seconds * 1e6 / rows as f64
    );
    assert!((long.robot.total_mass() - file.total_mass()).abs() < 1e-6);
    assert!(
        long.sensor_offset.force.norm() < 0.01,
        "{:?}",
        long.sensor_offset
    );
    for (s, l) in short.base.iter().zip(&long.base) {
        if let Some(sd) = s.standard_deviation() {
            assert!(
                (s.identified - l.identified).abs() <= 4.0 * sd + 1e-9 * s.file.abs(),
                "{}: {} from 10,000 rows (sd {sd:e}), {} from {rows}",
                s.formula,
                s.identified,
                l.identified
            );
        }
    }
    if let Some(mb) = memory {
        assert!(mb < 200.0, "peak memory {mb} MB");
    }
}
