//! The macro's work (parse, validate, generate) never panics, whatever the file holds: many
//! mutations of real robot files, each either generating code or returning located problems.

#[path = "support/cases.rs"]
mod cases;

use dh_codegen::{generate, parse_robot, Source};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const PIECES: &[&str] = &[
    "",
    " ",
    "\n",
    ":",
    "- ",
    "[",
    "]",
    "{",
    "}",
    ",",
    "'",
    "\"",
    "#",
    "&a",
    "*a",
    "!!str ",
    "~",
    "null",
    ".nan",
    ".inf",
    "-.inf",
    "1e999",
    "-1",
    "0",
    "1e-300",
    "9999999999999999999999",
    "0x10",
    "true",
    "yes",
    "mass",
    "inertia",
    "joints",
    "prismatic",
    "standard",
    "deg",
    "mm",
    "kg*mm^2",
    "\t",
    "---\n",
    "...",
    "  - ",
    "%YAML 1.2\n",
    "é",
    "\u{0}",
];

fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for _ in 0..rng.random_range(1..6) {
        if chars.is_empty() {
            break;
        }
        let at = rng.random_range(0..chars.len());
        match rng.random_range(0..4) {
            0 => {
                let end = (at + rng.random_range(1..40)).min(chars.len());
                chars.drain(at..end);
            }
            1 => {
                let piece = PIECES[rng.random_range(0..PIECES.len())];
                chars.splice(at..at, piece.chars());
            }
            2 => {
                // Duplicate a line: repeated keys, extra joints.
                let start = chars[..at]
                    .iter()
                    .rposition(|&c| c == '\n')
                    .map_or(0, |p| p + 1);
                let end = chars[at..]
                    .iter()
                    .position(|&c| c == '\n')
                    .map_or(chars.len(), |p| at + p + 1);
                let line: Vec<char> = chars[start..end].to_vec();
                chars.splice(end..end, line);
            }
            _ => {
                if chars[at].is_ascii_digit() {
                    chars[at] = char::from(b'0' + rng.random_range(0..10u8));
                } else {
                    chars[at] = ['-', '9', ' ', 'x', '.'][rng.random_range(0..5)];
                }
            }
        }
    }
    chars.into_iter().collect()
}

/// Generates code for a mutated file, with the f32 and batch variants (their own emitters), or
/// checks its problems are located and worded; true when the file was accepted.
fn accepted(text: &str) -> bool {
    match parse_robot("mutated.yaml", text) {
        Ok(robot) => {
            let tokens = generate(
                &robot,
                &Source {
                    display_path: "mutated.yaml",
                    origin: "mutated.yaml",
                    track: &[],
                },
                dh_codegen::variants::Variants {
                    f32: true,
                    batch: true,
                },
                &quote::quote!(::dh_dynamics),
            );
            assert!(!tokens.is_empty());
            true
        }
        Err(error) => {
            assert!(!error.problems.is_empty());
            assert!(error.problems.iter().all(|p| !p.message.is_empty()));
            false
        }
    }
}

/// (accepted, rejected) over `count` mutations drawn from `seed`; panics with the file that
/// made the macro's work panic.
fn mutations(originals: &[String], seed: u64, count: usize) -> (usize, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut accepted_count, mut rejected) = (0, 0);
    for i in 0..count {
        let text = mutate(&originals[i % originals.len()], &mut rng);
        match std::panic::catch_unwind(|| accepted(&text)) {
            Ok(true) => accepted_count += 1,
            Ok(false) => rejected += 1,
            Err(_) => panic!("panicked on this file:\n{text}"),
        }
    }
    (accepted_count, rejected)
}

#[test]
fn mutated_robot_files_never_panic() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    let originals: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap())
        .collect();
    // Two halves on two threads (CI has two cores); `.ci/run` draws 3000 in all.
    let half = cases::cases(300, 1500) as usize;
    let (a, b) = std::thread::scope(|scope| {
        let first = scope.spawn(|| mutations(&originals, 2026, half));
        let second = mutations(&originals, 2027, half);
        let first = first
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (first, second)
    });
    let (accepted, rejected) = (a.0 + b.0, a.1 + b.1);
    // The mutations must exercise both paths.
    assert!(
        accepted > half / 15 && rejected > 2 * half / 3,
        "accepted {accepted}, rejected {rejected}"
    );
}
