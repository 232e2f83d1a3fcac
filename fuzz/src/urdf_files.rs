//! Mutations of the URDFs in `validation/urdf`: attribute values replaced by hostile ones,
//! joint types changed, lines duplicated or deleted, the text cut short, with random tips and
//! locked joints. Each must be refused with located problems or converted; a converted robot
//! must weigh on its sensor with its total mass (the gravity wrench's force is m g) at a
//! random state. No panics.

use dh_model::urdf::{parse_urdf, JointPosition, UrdfOptions};
use dh_model::{reference, Chain};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

pub struct Outcome {
    pub inputs: usize,
    pub accepted: usize,
    pub findings: Vec<String>,
    pub elapsed: Duration,
}

const HOSTILE: [&str; 14] = [
    "nan",
    "inf",
    "-1",
    "0",
    "1e300",
    "-0",
    "",
    "1 2",
    "0 0 0",
    "1 0 0 0",
    "abc",
    "1e-300",
    "3.14159265359",
    "-1.5707963267948966",
];
const TYPES: [&str; 8] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "ball",
    "",
];

fn corpus() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../validation/urdf");
    let mut files = Vec::new();
    let mut stack = vec![std::path::PathBuf::from(dir)];
    while let Some(path) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&path) else {
            continue;
        };
        for entry in entries.flatten() {
            let p = entry.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "urdf") {
                files.extend(std::fs::read_to_string(&p).ok());
            }
        }
    }
    files.sort();
    files
}

/// Byte offsets of every attribute value (`"..."`) in the text.
fn values(text: &str) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let bytes = text.as_bytes();
    let mut i = 0;
    while i + 1 < bytes.len() {
        if bytes[i] == b'=' && bytes[i + 1] == b'"' {
            if let Some(end) = text[i + 2..].find('"') {
                spans.push((i + 2, i + 2 + end));
                i += end + 2;
            }
        }
        i += 1;
    }
    spans
}

fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut text = text.to_owned();
    for _ in 0..rng.random_range(1..4) {
        let spans = values(&text);
        match rng.random_range(0..6) {
            0 | 1 if !spans.is_empty() => {
                let (a, b) = spans[rng.random_range(0..spans.len())];
                let hostile = HOSTILE[rng.random_range(0..HOSTILE.len())];
                text.replace_range(a..b, hostile);
            }
            2 => {
                let found: Vec<usize> = text.match_indices("type=\"").map(|(i, _)| i + 6).collect();
                if let Some(&start) = found.get(rng.random_range(0..found.len().max(1))) {
                    if let Some(len) = text[start..].find('"') {
                        text.replace_range(
                            start..start + len,
                            TYPES[rng.random_range(0..TYPES.len())],
                        );
                    }
                }
            }
            3 => {
                let lines: Vec<&str> = text.lines().collect();
                if !lines.is_empty() {
                    let k = rng.random_range(0..lines.len());
                    let mut out: Vec<&str> = lines.clone();
                    if rng.random_bool(0.5) {
                        out.insert(k, lines[k]);
                    } else {
                        out.remove(k);
                    }
                    text = out.join("\n");
                }
            }
            4 => {
                let mut cut = rng.random_range(0..=text.len());
                while !text.is_char_boundary(cut) {
                    cut -= 1;
                }
                text.truncate(cut);
            }
            _ => {
                // Swap two attribute values (parents and children, masses and axes ...).
                if spans.len() >= 2 {
                    let (i, j) = (
                        rng.random_range(0..spans.len()),
                        rng.random_range(0..spans.len()),
                    );
                    let (first, second) = if spans[i].0 < spans[j].0 {
                        (spans[i], spans[j])
                    } else {
                        (spans[j], spans[i])
                    };
                    if first.1 <= second.0 {
                        let a = text[first.0..first.1].to_owned();
                        let b = text[second.0..second.1].to_owned();
                        text.replace_range(second.0..second.1, &a);
                        text.replace_range(first.0..first.1, &b);
                    }
                }
            }
        }
    }
    text
}

/// Link and joint names of a text, for random options.
fn names(text: &str, element: &str) -> Vec<String> {
    text.match_indices(&format!("<{element} name=\""))
        .filter_map(|(i, m)| {
            let start = i + m.len();
            text[start..]
                .find('"')
                .map(|len| text[start..start + len].to_owned())
        })
        .collect()
}

pub fn run(budget: Duration, seed: u64) -> Outcome {
    let corpus = corpus();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let started = Instant::now();
    let mut outcome = Outcome {
        inputs: 0,
        accepted: 0,
        findings: Vec::new(),
        elapsed: Duration::ZERO,
    };
    while started.elapsed() < budget && !corpus.is_empty() {
        let original = &corpus[rng.random_range(0..corpus.len())];
        let text = mutate(original, &mut rng);
        let links = names(original, "link");
        let joints = names(original, "joint");
        let options = UrdfOptions {
            tip: (rng.random_bool(0.3) && !links.is_empty())
                .then(|| links[rng.random_range(0..links.len())].clone()),
            locked: if rng.random_bool(0.3) && !joints.is_empty() {
                vec![(
                    joints[rng.random_range(0..joints.len())].clone(),
                    JointPosition {
                        radians: rng.random_range(-3.0..3.0),
                        metres: rng.random_range(-0.5..0.5),
                    },
                )]
            } else {
                Vec::new()
            },
            ..UrdfOptions::default()
        };
        outcome.inputs += 1;
        let result = catch_unwind(AssertUnwindSafe(|| {
            let conversion = match parse_urdf("fuzz.urdf", &text, &options) {
                Ok(conversion) => conversion,
                Err(error) => {
                    if error
                        .problems
                        .iter()
                        .any(|p| p.location.is_none() && p.path.is_root())
                    {
                        return Err(format!("a problem without a place: {error}"));
                    }
                    return Ok(false);
                }
            };
            let robot = &conversion.robot;
            let n = robot.dof();
            let q: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
            let rest = reference(&Chain::new(robot), &q, &vec![0.0; n], &vec![0.0; n]);
            let weight = robot.total_mass() * robot.gravity.norm();
            let force = rest.force.norm();
            if (force - weight).abs() > 1e-9 * weight.max(1.0) {
                return Err(format!("gravity force {force} N, total weight {weight} N"));
            }
            Ok(true)
        }));
        match result {
            Ok(Ok(accepted)) => outcome.accepted += usize::from(accepted),
            Ok(Err(why)) => outcome
                .findings
                .push(format!("{why}\noptions {options:?}\n{text}")),
            Err(_) => outcome
                .findings
                .push(format!("panic\noptions {options:?}\n{text}")),
        }
    }
    outcome.elapsed = started.elapsed();
    outcome
}
