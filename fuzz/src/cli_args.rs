//! The `dh` command's arguments: random command lines from its subcommands and options with
//! hostile values (NaN, infinities, huge and tiny numbers, empty and malformed lists, device
//! files, a FIFO, a folder, an input as `--out`), each run as a process with a time limit. Each
//! must end with a clear error or succeed: a panic (exit 101 or "panicked" on stderr), a
//! signal or a hang is a finding. Needs the release `dh` beside this binary (`.ci/run` builds
//! both at once); without it, it says so and tries nothing.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

pub struct Outcome {
    pub inputs: usize,
    pub succeeded: usize,
    pub findings: Vec<String>,
    pub elapsed: Duration,
    /// Why nothing was tried, if so.
    pub skipped: Option<String>,
}

/// One command line's time limit: far beyond any refusal, so that only a hang reaches it.
const LIMIT: Duration = Duration::from_secs(30);

const NUMBERS: [&str; 14] = [
    "nan", "inf", "-inf", "1e300", "-1", "0", "1e-300", "2", "0.5", "", "abc", "1,2", "1e9", "-0",
];

/// The scratch folder's files: a small log, a FIFO, a folder.
struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    fn new(seed: u64) -> Option<Scratch> {
        let dir = std::env::temp_dir().join(format!("dh-fuzz-cli-{}-{seed}", std::process::id()));
        std::fs::create_dir_all(dir.join("folder")).ok()?;
        let mut log = String::from("t,q1,q2,q3,q4,q5,q6,fx,fy,fz,mx,my,mz\n");
        for k in 0..400 {
            let t = k as f64 * 0.01;
            let q: Vec<String> = (0..6)
                .map(|j| format!("{}", (t * (1.0 + j as f64 * 0.3)).sin()))
                .collect();
            log += &format!("{t},{},1,2,-46000,3,4,5\n", q.join(","));
        }
        std::fs::write(dir.join("log.csv"), log).ok()?;
        // A copy of a robot file: given as both the robot and `--out`, it must survive.
        let kuka = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/kuka_kr1000.yaml");
        std::fs::copy(kuka, dir.join("robot.yaml")).ok()?;
        // A FIFO, where the platform has mkfifo; without it the path is just missing.
        let _ = Command::new("mkfifo")
            .arg(dir.join("fifo"))
            .stderr(Stdio::null())
            .status();
        Some(Scratch { dir })
    }

    fn path(&self, name: &str) -> String {
        self.dir.join(name).display().to_string()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn pick<'a>(rng: &mut ChaCha8Rng, items: &[&'a str]) -> &'a str {
    items[rng.random_range(0..items.len())]
}

/// A random command line.
fn command_line(rng: &mut ChaCha8Rng, scratch: &Scratch) -> Vec<String> {
    let robots = [
        scratch.path("robot.yaml"),
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../validation/urdf/ur_description/ur5_robot.urdf"
        )
        .to_owned(),
        "/dev/zero".to_owned(),
        "/dev/null".to_owned(),
        scratch.path("fifo"),
        scratch.path("folder"),
        "missing.yaml".to_owned(),
        scratch.path("log.csv"),
    ];
    let logs = [
        scratch.path("log.csv"),
        "/dev/zero".to_owned(),
        scratch.path("fifo"),
        scratch.path("folder"),
        scratch.path("robot.yaml"),
        "missing.csv".to_owned(),
    ];
    // Every output inside the scratch folder (or a device): the run never writes elsewhere.
    let outs = [
        scratch.path("out.yaml"),
        scratch.path("log.csv"),
        scratch.path("robot.yaml"),
        scratch.path("folder"),
        "/dev/full".to_owned(),
        String::new(),
    ];
    let robot = robots[rng.random_range(0..robots.len())].clone();
    let log = logs[rng.random_range(0..logs.len())].clone();
    let out = outs[rng.random_range(0..outs.len())].clone();
    let subcommand = pick(
        rng,
        &[
            "check", "expand", "convert", "excite", "identify", "payload", "bogus",
        ],
    );
    let mut args: Vec<String> = vec![subcommand.to_owned()];
    match subcommand {
        "identify" | "payload" => args.extend([robot, log]),
        "bogus" => {}
        _ => args.push(robot),
    }
    let options: &[&str] = match subcommand {
        "excite" => &[
            "--seconds",
            "--rate",
            "--period",
            "--harmonics",
            "--candidates",
            "--seed",
            "--criterion",
            "--out",
        ],
        "identify" => &[
            "--held-out",
            "--sigma",
            "--total-mass",
            "--cutoff",
            "--out",
            "--plots",
        ],
        "payload" => &["--max-mass", "--cutoff"],
        "convert" => &["--tip", "--lock", "--out"],
        _ => &["--out", "--tip"],
    };
    for _ in 0..rng.random_range(0..5) {
        let option = pick(rng, options);
        args.push(option.to_owned());
        let value = match option {
            "--out" | "--plots" => out.clone(),
            "--criterion" => pick(rng, &["condition", "d-optimal", "bogus", ""]).to_owned(),
            "--tip" => pick(rng, &["link_6", "nope", "", "base_link"]).to_owned(),
            "--lock" => pick(
                rng,
                &["shoulder_pan_joint=0.5", "j2=abc", "=", "x=1e300", ""],
            )
            .to_owned(),
            // Keep excite's rows few: its writer would otherwise take its time legitimately.
            "--candidates" | "--harmonics" => {
                pick(rng, &["0", "1", "2", "-1", "abc", "1e9"]).to_owned()
            }
            _ => pick(rng, &NUMBERS).to_owned(),
        };
        args.push(value);
    }
    // dh excite writes rate * seconds rows: bound them where both are sane numbers.
    if subcommand == "excite" {
        args.extend([
            "--seconds".into(),
            pick(rng, &["1", "nan", "1e300", "-1", "0"]).into(),
        ]);
        args.extend([
            "--rate".into(),
            pick(rng, &["50", "nan", "0", "1e9"]).into(),
        ]);
        if !args.iter().any(|a| a == "--candidates") {
            args.extend(["--candidates".into(), "2".into()]);
        }
    }
    args
}

/// Runs `dh` with `args`; a finding if it panics, dies by a signal or outlives [`LIMIT`].
fn run_one(dh: &Path, args: &[String]) -> Result<bool, String> {
    let mut child = Command::new(dh)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run {}: {e}", dh.display()))?;
    let started = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(status)) => {
                let mut stderr = String::new();
                if let Some(mut pipe) = child.stderr.take() {
                    use std::io::Read;
                    let _ = pipe.read_to_string(&mut stderr);
                }
                let panicked = status.code() == Some(101) || stderr.contains("panicked");
                return match (status.code(), panicked) {
                    (_, true) => Err(format!("dh {}: panicked\n{stderr}", args.join(" "))),
                    (None, _) => Err(format!(
                        "dh {}: killed by a signal\n{stderr}",
                        args.join(" ")
                    )),
                    (Some(code), false) => Ok(code == 0),
                };
            }
            Ok(None) if started.elapsed() > LIMIT => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!(
                    "dh {}: still running after {LIMIT:?}",
                    args.join(" ")
                ));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return Err(format!("dh {}: {e}", args.join(" "))),
        }
    }
}

pub fn run(budget: Duration, seed: u64) -> Outcome {
    let started = Instant::now();
    let mut outcome = Outcome {
        inputs: 0,
        succeeded: 0,
        findings: Vec::new(),
        elapsed: Duration::ZERO,
        skipped: None,
    };
    let dh = std::env::current_exe()
        .ok()
        .and_then(|exe| exe.parent().map(|dir| dir.join("dh")))
        .filter(|dh| dh.is_file());
    let (Some(dh), Some(scratch)) = (dh, Scratch::new(seed)) else {
        outcome.skipped =
            Some("no `dh` beside this binary (build -p dh-cli too) or no scratch folder".into());
        return outcome;
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xc11);
    let inputs =
        ["robot.yaml", "log.csv"].map(|name| (name, std::fs::read(scratch.dir.join(name)).ok()));
    while started.elapsed() < budget {
        let args = command_line(&mut rng, &scratch);
        outcome.inputs += 1;
        match run_one(&dh, &args) {
            Ok(ok) => outcome.succeeded += usize::from(ok),
            Err(finding) => outcome.findings.push(finding),
        }
        // An input given as `--out` is refused, never overwritten.
        for (name, before) in &inputs {
            let path = scratch.dir.join(name);
            if std::fs::read(&path).ok() != *before {
                outcome
                    .findings
                    .push(format!("dh {}: changed its input {name}", args.join(" ")));
                if let Some(bytes) = before {
                    let _ = std::fs::write(&path, bytes);
                }
            }
        }
    }
    outcome.elapsed = started.elapsed();
    outcome
}
