//! Mutations of logs as `dh identify` and `dh payload` read them (`read_log`): cells replaced
//! by hostile values, lines duplicated, deleted, swapped or cut short, header names renamed to
//! another column's, to a joint the robot lacks or to nonsense, quotes, blank lines and
//! byte-order marks, hostile derivative cut-offs, and a robot of another DOF. Each log must be
//! refused with an error naming the file (and a line within it, when it names one) or read
//! whole: as many rows in every quantity as in `t`, t increasing, every value finite. No
//! panics; the slowest input is reported.

use dh_identification::log::{read_log, DerivativeFilter};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

pub struct Outcome {
    pub inputs: usize,
    pub accepted: usize,
    pub findings: Vec<String>,
    pub slowest: Duration,
    pub elapsed: Duration,
}

const HOSTILE: [&str; 16] = [
    "nan",
    "inf",
    "-inf",
    "1e300",
    "-1e300",
    "1e-320",
    "-0",
    "",
    " ",
    "abc",
    "1,2",
    "\"3\"",
    "0x10",
    "1e",
    "+.5",
    "9999999999999999999999",
];
const CUTOFFS: [f64; 8] = [200.0, 5.0, 0.0, -1.0, f64::NAN, f64::INFINITY, 1e-30, 1e30];

/// A clean log of `dof` joints: `rows` rows at 1 kHz, with qd and qdd or without.
fn clean_log(dof: usize, rows: usize, derivatives: usize, rng: &mut ChaCha8Rng) -> String {
    let mut header = vec!["t".to_owned()];
    let kinds = ["q", "qd", "qdd"];
    for kind in &kinds[..1 + derivatives] {
        header.extend((1..=dof).map(|i| format!("{kind}{i}")));
    }
    header.extend(["fx", "fy", "fz", "mx", "my", "mz"].map(str::to_owned));
    let mut text = header.join(",") + "\n";
    let phases: Vec<f64> = (0..dof).map(|_| rng.random_range(0.0..6.0)).collect();
    for k in 0..rows {
        let t = k as f64 * 1e-3;
        let mut row = vec![t.to_string()];
        for order in 0..1 + derivatives {
            row.extend(phases.iter().map(|p| {
                let angle = 3.0 * t + p + order as f64 * std::f64::consts::FRAC_PI_2;
                (3f64.powi(order as i32) * angle.sin()).to_string()
            }));
        }
        row.extend((0..6).map(|a| (100.0 * (t + a as f64).cos()).to_string()));
        text += &(row.join(",") + "\n");
    }
    text
}

fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    for _ in 0..rng.random_range(0..4) {
        if lines.is_empty() {
            break;
        }
        let k = rng.random_range(0..lines.len());
        match rng.random_range(0..8) {
            0 | 1 => {
                let mut cells: Vec<String> = lines[k].split(',').map(str::to_owned).collect();
                let c = rng.random_range(0..cells.len());
                cells[c] = HOSTILE[rng.random_range(0..HOSTILE.len())].to_owned();
                lines[k] = cells.join(",");
            }
            2 => {
                if rng.random_bool(0.5) {
                    let line = lines[k].clone();
                    lines.insert(k, line);
                } else {
                    lines.remove(k);
                }
            }
            3 => {
                let j = rng.random_range(0..lines.len());
                lines.swap(k, j);
            }
            4 => {
                let mut names: Vec<String> = lines[0].split(',').map(str::to_owned).collect();
                let c = rng.random_range(0..names.len());
                names[c] = match rng.random_range(0..4) {
                    0 => names[rng.random_range(0..names.len())].clone(),
                    1 => "q0".to_owned(),
                    2 => format!("qd{}", rng.random_range(0..12)),
                    _ => "\u{feff}t".to_owned(),
                };
                lines[0] = names.join(",");
            }
            5 => {
                let extra = ["", "\u{feff}", "\"", "a,b,c", ",,,,"];
                lines.insert(k, extra[rng.random_range(0..extra.len())].to_owned());
            }
            6 => {
                let cut = rng.random_range(0..=lines[k].len());
                if lines[k].is_char_boundary(cut) {
                    lines.truncate(k + 1);
                    lines[k].truncate(cut);
                }
            }
            _ => lines[k].push_str(",7"),
        }
    }
    let mut out = lines.join("\n");
    if rng.random_bool(0.1) {
        out.insert(0, '\u{feff}');
    }
    out
}

/// What must hold of a log that was read.
fn check_accepted(log: &dh_identification::log::Log, dof: usize) -> Result<(), String> {
    let n = log.t.len();
    let rows = [
        log.q.len(),
        log.qd.len(),
        log.qdd.len(),
        log.wrench.as_ref().map_or(n, Vec::len),
        log.tau.as_ref().map_or(n, Vec::len),
        log.lines.len(),
    ];
    if rows.iter().any(|&r| r != n) {
        return Err(format!(
            "{n} times but rows {rows:?} (q, qd, qdd, wrench, tau, lines)"
        ));
    }
    if log.wrench.is_none() && log.tau.is_none() {
        return Err("a log read with neither the sensor nor the joint torques".into());
    }
    if log.t.windows(2).any(|w| w[1] <= w[0]) {
        return Err("t does not increase".into());
    }
    let joints = log.q.iter().chain(&log.qd).chain(&log.qdd);
    if joints.clone().any(|row| row.len() != dof) {
        return Err(format!("a joint row without {dof} values"));
    }
    let finite = log.t.iter().all(|v| v.is_finite())
        && joints.flatten().all(|v| v.is_finite())
        && log.wrench.iter().flatten().flatten().all(|v| v.is_finite())
        && log.tau.iter().flatten().flatten().all(|v| v.is_finite());
    if !finite {
        return Err("a value read is not finite".into());
    }
    Ok(())
}

pub fn run(budget: Duration, seed: u64) -> Outcome {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let started = Instant::now();
    let mut outcome = Outcome {
        inputs: 0,
        accepted: 0,
        findings: Vec::new(),
        slowest: Duration::ZERO,
        elapsed: Duration::ZERO,
    };
    while started.elapsed() < budget {
        let log_dof = rng.random_range(1..=7);
        let rows = rng.random_range(1..300);
        let derivatives = rng.random_range(0..3);
        let clean = clean_log(log_dof, rows, derivatives, &mut rng);
        let text = mutate(&clean, &mut rng);
        let dof = match rng.random_bool(0.8) {
            true => log_dof,
            false => rng.random_range(1..=8),
        };
        // Half the logs with the default cut-off, so that enough are read to check.
        let filter = DerivativeFilter {
            cutoff_hz: match rng.random_bool(0.5) {
                true => 20.0,
                false => CUTOFFS[rng.random_range(0..CUTOFFS.len())],
            },
        };
        let lines = text.lines().count() + 1;
        outcome.inputs += 1;
        let one = Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| {
            match read_log("fuzz.csv", &text, dof, &filter) {
                Ok(log) => check_accepted(&log, dof).map(|()| true),
                Err(error) => {
                    let message = error.to_string();
                    if !message.starts_with("fuzz.csv") || error.message.is_empty() {
                        return Err(format!("an error without the file or a message: {message}"));
                    }
                    match error.line {
                        Some(line) if line == 0 || line > lines => {
                            Err(format!("line {line} of a {lines}-line file: {message}"))
                        }
                        _ => Ok(false),
                    }
                }
            }
        }));
        outcome.slowest = outcome.slowest.max(one.elapsed());
        let context = || format!("dof {dof}, cut-off {} Hz\n{text}", filter.cutoff_hz);
        match result {
            Ok(Ok(accepted)) => outcome.accepted += usize::from(accepted),
            Ok(Err(why)) => outcome.findings.push(format!("{why}\n{}", context())),
            Err(_) => outcome.findings.push(format!("panic\n{}", context())),
        }
    }
    outcome.elapsed = started.elapsed();
    outcome
}
