//! `dh`: the command-line tool of dh-dynamics (`docs/cli.md`). Every command reads robots the
//! way `dh_robot!` does (robot files, URDFs, robot files that refer to URDFs) and reports a
//! bad input as `file:line:column: what is wrong`, with exit code 1.

mod check;
mod convert;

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
