//! `dh`: the command-line tool of dh-dynamics (`docs/cli.md`), the user's handle on every
//! stage of the pipeline (`docs/architecture.md`) without writing Rust. Every command reads
//! robots the way `dh_robot!` does (robot files, URDFs, robot files that refer to URDFs) and
//! reports a bad input as `file:line:column: what is wrong`, with exit code 1.
//!
//! One module per command: `check` (validate and count operations), `expand` (the generated
//! code), `convert` (a URDF to a robot file), `excite` (an excitation trajectory), `identify`
//! (a robot file from a log's sensor readings, with `identify_plots` for its figures;
//! `identify_torques` from its joint torques, `identify_combined` from both), `payload` (what
//! the robot carries, from a log); `output` writes a command's file, never over an input and
//! whole or not at all.

mod check;
mod convert;
mod excite;
mod identify;
mod identify_combined;
mod identify_plots;
mod identify_torques;
mod output;
mod payload;

use clap::{Args, Parser, Subcommand};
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

/// How a URDF's chain is taken: where it ends, the joints held still, the robot's name. For a
/// robot file these do nothing (a robot file that refers to a URDF says them itself).
#[derive(Args)]
struct ChainArgs {
    /// The URDF link the chain ends at (default: the end of the one chain of moving joints).
    #[arg(long, value_name = "LINK")]
    tip: Option<String>,
    /// Lock a URDF joint at a position, rad (revolute) or m (prismatic), as `JOINT=POSITION`
    /// (a gripper's fingers: `--lock finger_joint1=0`); may be repeated.
    #[arg(long = "lock", value_name = "JOINT=POSITION")]
    locked: Vec<String>,
    /// The robot's name, which names the generated type (default: the URDF's).
    #[arg(long)]
    name: Option<String>,
}

impl ChainArgs {
    /// The URDF options for reading `robot`; given for a robot file, they are an error rather
    /// than ignored.
    fn options_for(self, robot: &std::path::Path) -> Result<UrdfOptions, String> {
        let given = self.tip.is_some() || !self.locked.is_empty() || self.name.is_some();
        let robot_file = robot
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("yaml") || e.eq_ignore_ascii_case("yml"));
        if given && robot_file {
            return Err(format!(
                "{}: --tip, --lock and --name are for URDFs; a robot file that refers to a URDF \
                 says them itself (`tip:`, `locked:`, `name:`)",
                robot.display()
            ));
        }
        convert::options(self.tip, &self.locked, self.name)
    }
}

#[derive(Subcommand)]
enum Command {
    /// Validate a robot (robot file or URDF) and summarise it: joints, masses, op counts.
    Check {
        /// A robot file (`.yaml`) or a URDF (`.urdf`).
        robot: PathBuf,
        #[command(flatten)]
        chain: ChainArgs,
    },
    /// Print the code `dh_robot!` generates for a robot, formatted.
    Expand {
        /// A robot file (`.yaml`) or a URDF (`.urdf`).
        robot: PathBuf,
        #[command(flatten)]
        chain: ChainArgs,
    },
    /// Write an excitation trajectory for identification (CSV: t, q, qd, qdd), within the
    /// joints' limits, optimised for the condition number of the base regressor or for the
    /// information it carries (`--criterion`).
    Excite {
        /// A robot file (`.yaml`) or a URDF (`.urdf`); its joint limits bound the trajectory.
        robot: PathBuf,
        /// Length of the trajectory, s.
        #[arg(long)]
        seconds: f64,
        /// The CSV file to write (t in s, q in rad or m, qd in rad/s or m/s, qdd in rad/s^2 or
        /// m/s^2).
        #[arg(long)]
        out: PathBuf,
        /// Rows per second, Hz.
        #[arg(long, default_value_t = 1000.0)]
        rate: f64,
        /// Period of the Fourier series, s: the trajectory repeats after it.
        #[arg(long, default_value_t = 10.0)]
        period: f64,
        /// Harmonics of the Fourier series per joint (the highest frequency is
        /// harmonics / period, Hz).
        #[arg(long, default_value_t = 5)]
        harmonics: usize,
        /// Candidate trajectories tried before the best is refined.
        #[arg(long, default_value_t = 400)]
        candidates: usize,
        /// Seed of the random candidates: the same seed gives the same trajectory.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// What the search optimises; both figures are reported. d-optimal where the condition
        /// number stays large (past about 1e8 its gradients are numerically useless).
        #[arg(long, value_enum, default_value_t = excite::Criterion::Condition)]
        criterion: excite::Criterion,
    },
    /// Identify the robot's inertial parameters and the sensor's offset (from the sensor's
    /// readings), its drives (from the joint torques), or all of them at once (from both) from
    /// a log; write the identified robot file and report residuals on training and held-out
    /// rows.
    Identify {
        /// The robot file (`.yaml`) or URDF whose model is the starting point and the prior.
        robot: PathBuf,
        /// CSV with a header: t (s), q1..qN (rad or m), the sensor's fx, fy, fz (N), mx, my, mz
        /// (N*m) and/or the joint torques tau1..tauN (N*m or N), optionally qd1..qdN,
        /// qdd1..qddN (rad/s, rad/s^2; m/s, m/s^2).
        log: PathBuf,
        /// The identified robot file to write (format 1.2; `dh_robot!` compiles it).
        #[arg(long)]
        out: PathBuf,
        /// Fraction of the log, at its end, held out of the fit.
        #[arg(long, default_value_t = 0.25)]
        held_out: f64,
        /// The sensor's noise per sample: one value for every axis, two (forces in N, moments
        /// in N*m) or six (fx..mz); from torques alone, one value for every joint or one per
        /// joint. Default: estimated from what the fit leaves, per axis (joint).
        #[arg(long, value_delimiter = ',', num_args = 1..)]
        sigma: Vec<f64>,
        /// The joint torques' noise per sample (N*m, N), one value for every joint or one per
        /// joint: for a fit of both (or of the torques, instead of --sigma). Default:
        /// estimated.
        #[arg(long, value_delimiter = ',', num_args = 1..)]
        sigma_torques: Vec<f64>,
        /// The robot's total mass, kg, if it was weighed: a base sensor cannot tell it from an
        /// Fz offset, so without it the file's total mass is kept.
        #[arg(long)]
        total_mass: Option<f64>,
        /// Cut-off of the zero-phase filter when qd or qdd are estimated from q, Hz.
        #[arg(long, default_value_t = 20.0)]
        cutoff: f64,
        /// Also write figures (SVG and PNG) into this folder: the held-out residuals over time
        /// and the RMS per axis, before and after.
        #[arg(long)]
        plots: Option<PathBuf>,
        /// What to fit: the sensor's readings, the joint torques, or both at once. Default:
        /// what the log has (both, where it has both).
        #[arg(long, value_enum)]
        from: Option<identify::Source>,
    },
    /// Estimate the payload (ten parameters about {N}, with uncertainties) from a log of the
    /// robot moving with it: from the sensor's readings, the joint torques, or both.
    Payload {
        /// The robot file (`.yaml`) or URDF of the robot without the payload.
        robot: PathBuf,
        /// CSV of the robot moving with the payload, as for `dh identify`: t (s), q1..qN, the
        /// sensor's fx..mz (N, N*m) and/or tau1..tauN, optionally qd1..qdN, qdd1..qddN.
        log: PathBuf,
        /// The largest payload expected, kg (the prior's spread).
        #[arg(long, default_value_t = 1000.0)]
        max_mass: f64,
        /// Cut-off of the zero-phase filter when qd or qdd are estimated from q, Hz.
        #[arg(long, default_value_t = 20.0)]
        cutoff: f64,
        /// What to fit: as for `dh identify`. Default: what the log has (both, where it has
        /// both).
        #[arg(long, value_enum)]
        from: Option<identify::Source>,
    },
    /// Convert a URDF to the equivalent modified D-H robot file, written to standard output.
    Convert {
        /// The URDF (`.urdf`).
        urdf: PathBuf,
        #[command(flatten)]
        chain: ChainArgs,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check { robot, chain } => chain
            .options_for(&robot)
            .and_then(|options| load(&robot, &options))
            .map(|l| check::report(&l)),
        Command::Expand { robot, chain } => chain
            .options_for(&robot)
            .and_then(|options| load(&robot, &options))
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
            sigma_torques,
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
                    sigma_torques,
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
            from,
        } => load(&robot, &UrdfOptions::default()).and_then(|loaded| {
            let rows = identify::read(&loaded, &log, cutoff)?;
            payload::run(&loaded, &rows, &log, max_mass, from)
        }),
        Command::Convert { urdf, chain } => chain
            .options_for(&urdf)
            .and_then(|options| convert::run(&urdf, &options)),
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
