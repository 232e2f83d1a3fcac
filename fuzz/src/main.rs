//! Fuzzing for a bounded time: `cargo run --release -p dh-fuzz -- --seconds 60`.
//!
//! - Robot files: structure-aware mutations of the robot files in `robots/` (values replaced by
//!   hostile ones, joints duplicated past the limit, anchors and aliases that fan out, deep
//!   nesting, duplicate keys, byte-order marks, odd text), written back as YAML. Each must be
//!   refused with located problems or accepted; an accepted one is generated, and its recorded
//!   graph must agree with the f64 reference recursion at a random state. No panics; the
//!   slowest input is reported.
//! - URDFs: mutations of the URDFs in `validation/urdf` with random tips and locked joints;
//!   each refused with located problems or converted, and a converted robot weighs m g.
//! - Monitor streams: random sequences of sane, huge, tiny, non-finite, stale and late samples;
//!   afterwards the bias is finite and a 200 N push on sane samples is raised.
//! - Logs: mutated CSV text for `read_log` (hostile cells, lines duplicated, dropped, swapped
//!   or cut, header names renamed, hostile cut-offs, another DOF); each refused with the
//!   file's name and a line within it, or read whole with every value finite.
//!
//! - The `dh` command's arguments: random command lines with hostile values, device files, a
//!   FIFO and inputs as `--out`, each run as a process: an error or success, never a panic, a
//!   signal, a hang or an input overwritten.
//!
//! What it finds becomes a regression test (`tests/monitor_robustness.rs`,
//! `model/tests/bounded_cost.rs`, `model/src/robot_file.rs`); the run fails on any finding.

mod cli_args;
mod log_files;
mod monitor_streams;
mod robot_files;
mod urdf_files;

use clap::Parser;
use std::time::{Duration, Instant};

#[derive(Parser)]
#[command(
    about = "Bounded-time fuzzing of robot files, URDFs, logs, dh command lines and monitor sample streams"
)]
struct Args {
    /// Seconds for each of the five fuzzers (they run at once, each on its own thread).
    #[arg(long, default_value_t = 30.0)]
    seconds: f64,
    /// Seed of the random mutations (the run is reproducible for a seed and a count).
    #[arg(long, default_value_t = 2026)]
    seed: u64,
}

fn main() {
    let args = Args::parse();
    let budget = Duration::from_secs_f64(args.seconds.max(0.0));
    // The five fuzzers at once, each for the budget of wall time: on two cores, each gets about
    // half a core.
    let (files, urdfs, logs, commands, (streams, streams_elapsed)) = std::thread::scope(|scope| {
        let files = scope.spawn(|| robot_files::run(budget, args.seed));
        let commands = scope.spawn(|| cli_args::run(budget, args.seed));
        let urdfs = scope.spawn(|| urdf_files::run(budget, args.seed));
        let logs = scope.spawn(|| log_files::run(budget, args.seed));
        let started = Instant::now();
        let streams = monitor_streams::run(budget, args.seed);
        let streams = (streams, started.elapsed());
        (
            files
                .join()
                .unwrap_or_else(|p| std::panic::resume_unwind(p)),
            urdfs
                .join()
                .unwrap_or_else(|p| std::panic::resume_unwind(p)),
            logs.join().unwrap_or_else(|p| std::panic::resume_unwind(p)),
            commands
                .join()
                .unwrap_or_else(|p| std::panic::resume_unwind(p)),
            streams,
        )
    });
    println!(
        "robot files: {} inputs in {:.1} s ({} accepted, {} refused), slowest {:.0} ms, {} findings",
        files.inputs,
        files.elapsed.as_secs_f64(),
        files.accepted,
        files.refused,
        files.slowest.as_secs_f64() * 1e3,
        files.findings.len()
    );
    println!(
        "URDFs: {} inputs in {:.1} s ({} converted), {} findings",
        urdfs.inputs,
        urdfs.elapsed.as_secs_f64(),
        urdfs.accepted,
        urdfs.findings.len()
    );
    println!(
        "logs: {} inputs in {:.1} s ({} read), slowest {:.0} ms, {} findings",
        logs.inputs,
        logs.elapsed.as_secs_f64(),
        logs.accepted,
        logs.slowest.as_secs_f64() * 1e3,
        logs.findings.len()
    );
    match &commands.skipped {
        Some(why) => println!("dh command lines: none tried: {why}"),
        None => println!(
            "dh command lines: {} in {:.1} s ({} succeeded), {} findings",
            commands.inputs,
            commands.elapsed.as_secs_f64(),
            commands.succeeded,
            commands.findings.len()
        ),
    }
    println!(
        "monitor streams: {} sequences ({} samples) in {:.1} s, {} findings",
        streams.sequences,
        streams.samples,
        streams_elapsed.as_secs_f64(),
        streams.findings.len()
    );
    let findings: Vec<String> = files
        .findings
        .into_iter()
        .chain(urdfs.findings)
        .chain(logs.findings)
        .chain(commands.findings)
        .chain(streams.findings)
        .collect();
    for finding in findings.iter().take(10) {
        eprintln!("finding:\n{finding}\n");
    }
    if !findings.is_empty() {
        std::process::exit(1);
    }
}
