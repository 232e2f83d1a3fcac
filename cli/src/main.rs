//! `dh`: the command-line tool of dh-dynamics (`docs/cli.md`), the user's handle on every
//! stage of the pipeline (`docs/architecture.md`) without writing Rust. Every command reads
//! robots the way `dh_robot!` does (robot files, URDFs, robot files that refer to URDFs) and
//! reports a bad input as `file:line:column: what is wrong`, with exit code 1.
//!
//! One module per command: `check` (validate and count operations), `expand` (the generated
//! code), `convert` (a URDF to a robot file), `excite` (an excitation trajectory), `identify`
//! (a robot file from a log, with `identify_plots` for its figures), `payload` (what the robot
//! carries, from a log); `output` writes a command's file, never over an input and whole or
//! not at all.

mod check;
mod convert;
mod excite;
mod identify;
mod identify_plots;
mod identify_torques;
mod output;
mod payload;

use clap::{Parser, Subcommand};
use dh_model::urdf::UrdfOptions;
use dh_model::{load_robot, Loaded};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "dh",
    version,
    about = "Robot files and URDFs in, dynamics code and reports out"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a robot (robot file or URDF) and summarise it: joints, masses, op counts.
    Check {
        /// A robot file (`.yaml`) or a URDF (`.urdf`).
        robot: PathBuf,
    },
    /// Print the code `dh_robot!` generates for a robot, formatted.
    Expand { robot: PathBuf },
    /// Write an excitation trajectory for identification (CSV: t, q, qd, qdd), within the
    /// joints' limits, optimised for the condition number of the base regressor or for the
    /// information it carries (`--criterion`).
    Excite {
        robot: PathBuf,
        /// Length of the trajectory, s.
        #[arg(long)]
        seconds: f64,
        #[arg(long)]
        out: PathBuf,
        /// Rows per second.
        #[arg(long, default_value_t = 1000.0)]
        rate: f64,
        /// Period of the Fourier series, s.
        #[arg(long, default_value_t = 10.0)]
        period: f64,
        #[arg(long, default_value_t = 5)]
        harmonics: usize,
        /// Candidate trajectories tried.
        #[arg(long, default_value_t = 400)]
        candidates: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// What the search optimises; both figures are reported. d-optimal where the condition
        /// number stays large (past about 1e8 its gradients are numerically useless).
        #[arg(long, value_enum, default_value_t = excite::Criterion::Condition)]
        criterion: excite::Criterion,
    },
    /// Identify the robot's inertial parameters and the sensor's offset (from the sensor's
    /// readings) or its drives (from the joint torques) from a log; write the identified robot
    /// file and report residuals on training and held-out rows.
    Identify {
        robot: PathBuf,
        /// CSV: t, q1..qN, the sensor's fx, fy, fz, mx, my, mz or the joint torques
        /// tau1..tauN, optionally qd1..qdN, qdd1..qddN.
        log: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Fraction of the log, at its end, held out of the fit.
        #[arg(long, default_value_t = 0.25)]
        held_out: f64,
        /// The sensor's noise per sample: one value for every axis, two (forces in N, moments
        /// in N*m) or six (fx..mz); from torques, one value for every joint or one per joint.
        /// Default: estimated from what the fit leaves, per axis (joint).
        #[arg(long, value_delimiter = ',', num_args = 1..)]
        sigma: Vec<f64>,
        /// The robot's total mass, kg, if it was weighed: a base sensor cannot tell it from an
        /// Fz offset, so without it the file's total mass is kept.
        #[arg(long)]
        total_mass: Option<f64>,
        /// Cut-off of the zero-phase filter when qd or qdd are estimated, Hz.
        #[arg(long, default_value_t = 20.0)]
        cutoff: f64,
        /// Also write figures (SVG and PNG) into this folder: the held-out residuals over time
        /// and the RMS per axis, before and after.
        #[arg(long)]
        plots: Option<PathBuf>,
        /// What to fit: the sensor's readings or the joint torques. Default: what the log has
        /// (a log with both must choose).
        #[arg(long, value_enum)]
        from: Option<identify::Source>,
    },
    /// Estimate the payload (ten parameters about {N}, with uncertainties) from a log of the
    /// robot moving with it.
    Payload {
        robot: PathBuf,
        log: PathBuf,
        /// The largest payload expected, kg (the prior's spread).
        #[arg(long, default_value_t = 1000.0)]
        max_mass: f64,
        #[arg(long, default_value_t = 20.0)]
        cutoff: f64,
    },
    /// Convert a URDF to the equivalent modified D-H robot file, written to standard output.
    Convert {
        urdf: PathBuf,
        /// The link the chain ends at (default: the end of the one chain of moving joints).
        #[arg(long)]
        tip: Option<String>,
        /// Lock a joint at a position (rad or m), as `JOINT=POSITION`; may be repeated.
        #[arg(long = "lock", value_name = "JOINT=POSITION")]
        locked: Vec<String>,
        /// The robot's name (default: the URDF's).
        #[arg(long)]
        name: Option<String>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check { robot } => {
            load(&robot, &UrdfOptions::default()).map(|l| check::report(&l))
        }
        Command::Expand { robot } => load(&robot, &UrdfOptions::default())
            .map(|loaded| dh_codegen::pretty(&loaded.robot, &robot.to_string_lossy())),
        Command::Excite {
            robot,
            seconds,
            out,
            rate,
            period,
            harmonics,
            candidates,
            seed,
            criterion,
        } => load(&robot, &UrdfOptions::default()).and_then(|loaded| {
            let config = dh_identification::excitation::ExcitationConfig {
                period,
                harmonics,
                candidates,
                seed,
                criterion: criterion.into(),
                ..Default::default()
            };
            excite::run(
                &loaded,
                &out,
                &excite::Options {
                    seconds,
                    rate,
                    config,
                },
            )
        }),
        Command::Identify {
            robot,
            log,
            out,
            held_out,
            sigma,
            total_mass,
            cutoff,
            plots,
            from,
        } => load(&robot, &UrdfOptions::default()).and_then(|loaded| {
            identify::run(
                &loaded,
                &log,
                &out,
                &identify::Options {
                    held_out,
                    sigma,
                    total_mass,
                    cutoff,
                    plots,
                    from,
                },
            )
        }),
        Command::Payload {
            robot,
            log,
            max_mass,
            cutoff,
        } => load(&robot, &UrdfOptions::default()).and_then(|loaded| {
            let rows = identify::read(&loaded, &log, cutoff)?;
            payload::run(&loaded, &rows, &log, max_mass)
        }),
        Command::Convert {
            urdf,
            tip,
            locked,
            name,
        } => convert::options(tip, &locked, name).and_then(|options| convert::run(&urdf, &options)),
    };
    match result {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("{message}");
            ExitCode::FAILURE
        }
    }
}

/// The robot at `path`, or the file's errors, one per line.
fn load(path: &std::path::Path, options: &UrdfOptions) -> Result<Loaded, String> {
    load_robot(&path.to_string_lossy(), path, options).map_err(|e| e.to_string())
}
