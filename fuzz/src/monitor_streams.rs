//! Random sample streams for the collision monitor: no sequence may leave it unable to raise a
//! 200 N push on sane samples, and its bias stays finite.

use dh_dynamics::{CollisionMonitor, MonitorConfig, RobotDynamics, Wrench};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::{Duration, Instant};

// The bundled robot file, by name.
dh_dynamics::dh_robot!("kuka_kr1000.yaml");

const Q: [f64; 6] = [0.3, -0.4, 0.6, 0.2, 0.5, -0.3];
const DT: f64 = 1e-3;

fn at_rest() -> Wrench {
    KukaKr1000Titan.gravity_wrench(&Q) + Wrench::from_arrays([12.0, -7.0, 30.0], [3.0, -2.0, 1.0])
}

const ODD: &[f64] = &[
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1.7e308,
    -1.7e308,
    1e155,
    1e30,
    1e-300,
    -1e-310,
    50.0,
    -5e3,
];

pub struct Report {
    pub sequences: usize,
    pub samples: usize,
    pub findings: Vec<String>,
}

/// Sane samples from `t`, then a push: whether the monitor reports a contact during it (raised
/// then, or still standing from before: after a wrong tare it may alarm from the start, which
/// is not blindness), and why not, if not.
fn push_is_raised(
    monitor: &mut CollisionMonitor<KukaKr1000Titan, 6>,
    t: f64,
) -> Result<(), String> {
    let push = Wrench::from_arrays([200.0, 0.0, 0.0], [0.0, 300.0, 0.0]);
    let _ = monitor.update(t, &at_rest(), &Q, &[0.0; 6], &[0.0; 6]);
    for k in 1..=400 {
        let raw = if k > 300 { at_rest() + push } else { at_rest() };
        match monitor.update(t + k as f64 * DT, &raw, &Q, &[0.0; 6], &[0.0; 6]) {
            Ok(status)
                if k > 300 && (status.event.is_some() || (k == 400 && status.in_contact)) =>
            {
                return Ok(())
            }
            Ok(_) => {}
            Err(e) => return Err(format!("a sane sample was refused: {e}")),
        }
    }
    Err("the push was not raised".to_owned())
}

pub fn run(budget: Duration, seed: u64) -> Report {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let started = Instant::now();
    let mut report = Report {
        sequences: 0,
        samples: 0,
        findings: Vec::new(),
    };
    while started.elapsed() < budget && report.findings.len() < 10 {
        let mut monitor = CollisionMonitor::new(KukaKr1000Titan, MonitorConfig::default())
            .expect("default settings");
        monitor.tare([(&at_rest(), &Q)]).expect("a sane tare");
        let mut t = 0.0f64;
        let mut log = Vec::new();
        for _ in 0..rng.random_range(1..60) {
            let (mut raw, mut q, mut qd, mut qdd) = (at_rest(), Q, [0.0; 6], [0.0; 6]);
            let mut time = t + rng.random_range(0.0..2e-3);
            let value = ODD[rng.random_range(0..ODD.len())];
            let k = rng.random_range(0..6);
            match rng.random_range(0..8) {
                0 => raw[k] = value,
                1 => q[k] = value,
                2 => qd[k] = value,
                3 => qdd[k] = value,
                4 => time = value,
                5 => time = t - rng.random_range(0.0..2.0),
                6 => time = t + rng.random_range(0.0..3.0),
                _ => {}
            }
            if rng.random_bool(0.05) {
                let _ = monitor.tare([(&raw, &q)]);
                log.push(format!("tare raw {raw:?} q {q:?}"));
                continue;
            }
            let before = monitor.bias();
            let result = monitor.update(time, &raw, &q, &qd, &qdd);
            report.samples += 1;
            log.push(format!(
                "update t {time} raw {raw:?} q {q:?} qd {qd:?} qdd {qdd:?} -> {result:?}"
            ));
            match result {
                // A refused sample, a gap's included, changes nothing: the stream goes on from
                // the last sample accepted (one that continues from a gap is accepted).
                Ok(_) => t = time,
                Err(_) if monitor.bias() != before => {
                    report.findings.push(format!(
                        "a refused sample changed the bias:\n{}",
                        log.join("\n")
                    ));
                }
                Err(_) => {}
            }
            if !monitor.bias().is_finite() {
                report
                    .findings
                    .push(format!("the bias is not finite:\n{}", log.join("\n")));
                break;
            }
        }
        report.sequences += 1;
        if let Err(why) = push_is_raised(&mut monitor, t.max(0.0) + 1.0) {
            report
                .findings
                .push(format!("{why}, after:\n{}", log.join("\n")));
        }
    }
    report
}
