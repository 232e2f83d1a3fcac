//! The monitor carrying a payload: a known payload set by the controller, an
//! announced grasp estimated and adopted, a contact during the change, and a grasp nobody
//! announced. The "real robot" is the generated code with the payload attached (checked
//! against Pinocchio and MuJoCo in tests/payload.rs), plus Gaussian sensor noise and, for
//! contacts, the quasi-static wrench of a push on the forearm.

use dh_dynamics::{CollisionMonitor, Health, MonitorConfig, Payload, PayloadPhase, Wrench};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");
use KukaKr1000Titan as Kuka;

const DT: f64 = 1e-3;

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let (u, v): (f64, f64) = (rng.random_range(1e-12..1.0), rng.random());
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// 1000 kg, 250 mm off the flange: a KR 1000 at its rated load.
fn load() -> Payload {
    Payload::new(
        1000.0,
        [0.05, -0.1, 0.25],
        [110.0, 95.0, 70.0, 5.0, -3.0, 2.0],
    )
    .unwrap()
}

fn motion(t: f64) -> ([f64; 6], [f64; 6], [f64; 6]) {
    let amplitude = [0.6, 0.3, 0.35, 0.9, 0.6, 1.2];
    let period = [4.0, 5.2, 3.6, 2.8, 2.4, 2.0];
    let mut state = ([0.0; 6], [0.0; 6], [0.0; 6]);
    for i in 0..6 {
        let w = std::f64::consts::TAU / period[i];
        let phase = 0.7 * i as f64;
        state.0[i] = amplitude[i] * (w * t + phase).sin() + [0.0, -0.6, 0.9, 0.0, 0.5, 0.0][i];
        state.1[i] = amplitude[i] * w * (w * t + phase).cos();
        state.2[i] = -amplitude[i] * w * w * (w * t + phase).sin();
    }
    state
}

/// A push of `newtons` straight down on the forearm (link 4's capsule, 70 % along it).
fn push(q: &[f64; 6], newtons: f64) -> Wrench {
    let forearm = Kuka::capsules(q)[3].unwrap();
    let point = Vector3::from(forearm.to) * 0.7 + Vector3::from(forearm.from) * 0.3;
    let force = Vector3::new(0.0, 0.0, -newtons);
    Wrench::new(force, point.cross(&force))
}

struct Cell {
    rng: ChaCha8Rng,
    monitor: CollisionMonitor<Kuka, 6>,
    t: f64,
}

impl Cell {
    fn new(seed: u64) -> Cell {
        let mut monitor = CollisionMonitor::new(Kuka, MonitorConfig::default()).unwrap();
        let (q, ..) = motion(0.0);
        let rest = Kuka::gravity_wrench(&q);
        monitor.tare([(&rest, &q)]).unwrap();
        Cell {
            rng: ChaCha8Rng::seed_from_u64(seed),
            monitor,
            t: 0.0,
        }
    }

    /// One 1 kHz sample of the robot carrying `carried`, with `contact` added; returns whether
    /// a contact was raised on it.
    fn sample(&mut self, carried: &Payload, contact: f64) -> bool {
        self.t += DT;
        let (q, qd, qdd) = motion(self.t);
        let noise: [f64; 6] = std::array::from_fn(|_| 5.0 * gaussian(&mut self.rng));
        let raw = Kuka::base_wrench_with_payload(&q, &qd, &qdd, carried)
            + Wrench::from(noise)
            + push(&q, contact);
        let status = self.monitor.update(self.t, &raw, &q, &qd, &qdd).unwrap();
        status.event.is_some()
    }

    fn run(&mut self, seconds: f64, carried: &Payload, contact: f64) -> usize {
        let samples = (seconds / DT).round() as usize;
        (0..samples)
            .filter(|_| self.sample(carried, contact))
            .count()
    }
}

#[test]
fn a_payload_set_by_the_controller_is_compensated() {
    let mut cell = Cell::new(1);
    cell.monitor.set_payload(load());
    assert_eq!(cell.monitor.payload(), &load());
    // Ten seconds carrying 1000 kg: nothing raised.
    assert_eq!(cell.run(10.0, &load(), 0.0), 0);
    // A 200 N push while carrying it is.
    assert_eq!(cell.run(0.3, &load(), 200.0), 1);
}

#[test]
fn a_grasp_nobody_announced_raises_a_contact() {
    let mut cell = Cell::new(2);
    assert_eq!(cell.run(1.0, &Payload::NONE, 0.0), 0);
    // The part appears on the flange without a word from the controller: the monitor must not
    // take it for drift or adopt it.
    let raised = cell.run(0.05, &load(), 0.0);
    assert_eq!(raised, 1);
    assert!(cell.monitor.in_contact());
    assert_eq!(cell.monitor.payload(), &Payload::NONE);
}

#[test]
fn an_announced_grasp_is_estimated_adopted_and_watched_after() {
    let mut cell = Cell::new(3);
    assert_eq!(cell.run(1.0, &Payload::NONE, 0.0), 0);
    // The controller closes the gripper on a part it believes weighs about 900 kg.
    let expected =
        Payload::new(900.0, [0.0, 0.0, 0.2], [100.0, 100.0, 70.0, 0.0, 0.0, 0.0]).unwrap();
    assert_eq!(cell.monitor.health(), Health::Detecting);
    cell.monitor.begin_payload_change(&expected);
    assert_eq!(cell.monitor.health(), Health::SettlingPayload);
    cell.sample(&Payload::NONE, 0.0);
    assert_eq!(cell.monitor.health(), Health::SettlingPayload);
    // The part leaves the table over 0.3 s: a ramp that is neither payload nor contact.
    let mut raised = 0;
    for k in 0..300 {
        let share = k as f64 / 300.0;
        let partial = Payload::new(
            1000.0 * share,
            [0.05, -0.1, 0.25],
            [
                110.0 * share,
                95.0 * share,
                70.0 * share,
                5.0 * share,
                -3.0 * share,
                2.0 * share,
            ],
        )
        .unwrap();
        raised += usize::from(cell.sample(&partial, 0.0));
    }
    // Then the motion that follows; the estimate is adopted after settling and 2 s.
    let mut adopted = None;
    for _ in 0..2500 {
        cell.t += DT;
        let (q, qd, qdd) = motion(cell.t);
        let noise: [f64; 6] = std::array::from_fn(|_| 5.0 * gaussian(&mut cell.rng));
        let raw = Kuka::base_wrench_with_payload(&q, &qd, &qdd, &load()) + Wrench::from(noise);
        let status = cell.monitor.update(cell.t, &raw, &q, &qd, &qdd).unwrap();
        raised += usize::from(status.event.is_some());
        if let Some(estimate) = status.payload_adopted {
            adopted = Some(estimate);
            break;
        }
    }
    assert_eq!(raised, 0, "the payload step raised a contact");
    let estimate = adopted.expect("no payload adopted");
    let mass_error = (estimate.payload.mass() - 1000.0) / 1000.0;
    let com_error = (estimate.payload.com() - load().com()).norm();
    println!(
        "adopted: mass {:+.3} %, COM {:.2} mm",
        100.0 * mass_error,
        1e3 * com_error
    );
    assert!(mass_error.abs() < 0.005 && com_error < 0.005);
    assert_eq!(cell.monitor.payload(), &estimate.payload);
    assert_eq!(cell.monitor.health(), Health::Detecting);
    // Carrying it, quiet for ten seconds, and a 200 N push is raised.
    assert_eq!(cell.run(10.0, &load(), 0.0), 0);
    assert_eq!(cell.run(0.3, &load(), 200.0), 1);
}

#[test]
fn a_contact_during_the_change_is_raised_and_kept_out_of_the_estimate() {
    let mut cell = Cell::new(4);
    cell.run(0.5, &Payload::NONE, 0.0);
    cell.monitor.begin_payload_change(&Payload::NONE);
    // Grasped at once; settling, then the first running estimate.
    cell.run(0.5 + 0.2, &load(), 0.0);
    assert!(matches!(
        cell.monitor.payload_change(),
        Some((PayloadPhase::Estimating { .. }, _))
    ));
    // A 1 kN push during the estimation (thresholds are wider then) is raised.
    let raised = cell.run(0.3, &load(), 1000.0);
    assert_eq!(raised, 1);
    // The estimate adopted afterwards did not take the push for payload.
    let mut adopted = None;
    for _ in 0..3000 {
        cell.t += DT;
        let (q, qd, qdd) = motion(cell.t);
        let raw = Kuka::base_wrench_with_payload(&q, &qd, &qdd, &load());
        let status = cell.monitor.update(cell.t, &raw, &q, &qd, &qdd).unwrap();
        if let Some(estimate) = status.payload_adopted {
            adopted = Some(estimate);
            break;
        }
    }
    let estimate = adopted.expect("no payload adopted");
    assert!(
        (estimate.payload.mass() - 1000.0).abs() < 5.0,
        "{}",
        estimate.payload.mass()
    );
}
