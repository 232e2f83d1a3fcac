//! The collision monitor and contact localisation on the KUKA, with hand-made sensor data.

use dh_dynamics::{
    locate_contact, Axis, Capsule, CollisionMonitor, MonitorConfig, MonitorError, RobotDynamics,
    Wrench,
};
use nalgebra::Vector3;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");

use KukaKr1000Titan as Kuka;
const Q: [f64; 6] = [0.3, -0.4, 0.6, 0.2, 0.5, -0.3];
const ZERO: [f64; 6] = [0.0; 6];

fn bias() -> Wrench {
    Wrench::from_arrays([12.0, -7.0, 30.0], [3.0, -2.0, 1.0])
}

fn tared() -> CollisionMonitor<Kuka, 6> {
    let mut monitor = CollisionMonitor::new(Kuka, MonitorConfig::default()).unwrap();
    let raw = Kuka::gravity_wrench(&Q) + bias();
    monitor.tare([(&raw, &Q), (&raw, &Q)]).unwrap();
    monitor
}

/// What a contact force `f` at point `p` (both in {S}) adds to the sensor reading: the robot
/// passes the push on to the sensor.
fn contact(f: Vector3<f64>, p: Vector3<f64>) -> Wrench {
    Wrench::new(f, p.cross(&f))
}

#[test]
fn at_rest_and_moving_without_contact_it_stays_quiet() {
    let mut monitor = tared();
    assert!((monitor.bias().force - bias().force).norm() < 1e-9);
    let (qd, qdd) = (
        [0.5, -0.3, 0.2, 0.8, -0.6, 1.0],
        [1.0, 0.5, -1.5, 2.0, 0.3, -0.7],
    );
    for k in 0..500 {
        let t = k as f64 * 1e-3;
        let raw = Kuka::base_wrench(&Q, &qd, &qdd) + bias();
        let status = monitor.update(t, &raw, &Q, &qd, &qdd).unwrap();
        assert!(!status.in_contact && status.event.is_none());
        assert!(status.compensated.to_array().iter().all(|v| v.abs() < 1e-6));
        // The threshold grows with the predicted dynamic wrench.
        assert!(status.threshold.force[0] > MonitorConfig::default().force_threshold);
    }
}

#[test]
fn one_outlier_sample_raises_no_contact_but_a_push_of_its_size_does() {
    // The 2 ms filter spread one +140 N sample over the samples after it (47, 31 and 21 N):
    // three in a row above 20 N, so the debounce of 3 raised a contact.
    let spike = Wrench::from_arrays([140.0, 0.0, 0.0], [0.0; 3]);
    let at_rest = Kuka::gravity_wrench(&Q) + bias();
    for outliers in [1, 2] {
        let mut monitor = tared();
        for k in 0..100 {
            let raw = match (50..50 + outliers).contains(&k) {
                true => at_rest + spike,
                false => at_rest,
            };
            let status = monitor
                .update(k as f64 * 1e-3, &raw, &Q, &ZERO, &ZERO)
                .unwrap();
            assert!(
                !status.in_contact && status.event.is_none(),
                "{outliers} outliers: a contact at sample {k}"
            );
        }
    }
    // The same force held raises a contact on the third sample above threshold.
    let mut monitor = tared();
    let raised: Vec<usize> = (0..100)
        .filter_map(|k| {
            let raw = if k >= 50 { at_rest + spike } else { at_rest };
            let status = monitor
                .update(k as f64 * 1e-3, &raw, &Q, &ZERO, &ZERO)
                .unwrap();
            status.event.map(|_| k)
        })
        .collect();
    assert_eq!(raised, vec![52]);
}

/// A point on the forearm's (link 4's) surface that a pusher can reach, and the outward normal
/// there: the approach path (the line outside the contact, sampled) keeps clear of every other
/// link's capsule.
fn exposed_forearm_point(capsules: &[Option<Capsule>; 6]) -> (Vector3<f64>, Vector3<f64>) {
    let forearm = capsules[3].unwrap();
    let (a, b) = (forearm.from, forearm.to);
    let axis = (b - a).normalize();
    let side = axis.cross(&Vector3::z()).normalize();
    let up = axis.cross(&side);
    let clear = |point: Vector3<f64>, normal: Vector3<f64>| {
        (1..400).all(|k| {
            let x = point + normal * (k as f64 * 0.01);
            capsules
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != 3)
                .all(|(_, c)| c.unwrap().signed_distance(&x) > 0.0)
        })
    };
    (0..24)
        .map(|k| {
            let phi = k as f64 * std::f64::consts::TAU / 24.0;
            let normal = side * phi.cos() + up * phi.sin();
            (a + (b - a) * 0.7 + normal * forearm.radius, normal)
        })
        .find(|(p, n)| clear(*p, *n))
        .expect("some side of the forearm is exposed")
}

#[test]
fn a_push_raises_one_event_after_the_debounce_and_clears_with_hysteresis() {
    let mut monitor = tared();
    let capsules = Kuka::capsules(&Q);
    let (point, normal) = exposed_forearm_point(&capsules);
    let push = -normal * 100.0;
    let config = *monitor.config();
    let mut events = Vec::new();
    for k in 0..400 {
        let t = k as f64 * 1e-3;
        let touching = (100..200).contains(&k);
        let mut raw = Kuka::gravity_wrench(&Q) + bias();
        if touching {
            raw += contact(push, point);
        }
        let status = monitor.update(t, &raw, &Q, &ZERO, &ZERO).unwrap();
        if let Some(event) = status.event {
            events.push((k, event));
        }
        if k == 150 {
            assert!(status.in_contact);
        }
    }
    assert_eq!(events.len(), 1, "{events:?}");
    let (k, event) = events[0];
    // The filter (2 ms) takes a sample or two to cross the threshold, then the debounce.
    assert!(
        (100 + config.debounce_samples as usize - 1..100 + config.debounce_samples as usize + 4)
            .contains(&k),
        "at sample {k}"
    );
    assert!(event.onset >= 0.1 && event.onset <= event.time);
    assert!(event.ratio > 1.0);
    assert!(matches!(
        event.axis,
        Axis::Fx | Axis::Fy | Axis::Fz | Axis::Mx | Axis::My | Axis::Mz
    ));
    assert!(!monitor.in_contact(), "cleared after the push ended");
    // The event's wrench puts the contact back where it was.
    let estimate = locate_contact(&contact(push, point), &capsules, 5.0).unwrap();
    assert_eq!(estimate.link, 3);
    assert!(estimate.on_surface);
    assert!(
        (estimate.point - point).norm() < 1e-9,
        "{:?} vs {point:?}",
        estimate.point
    );
}

#[test]
fn the_contact_impulse_locates_an_impact_that_the_robot_absorbs_at_first() {
    // An impact that accelerates the robot: while it lasts the base sees only part of it (the
    // rest, `absorbed`, goes into the robot's momentum, and not along the contact's line); the
    // servo hands that momentum to the base afterwards. No single sample puts the contact in
    // the right place; the integral does.
    let config = MonitorConfig {
        filter_time_constant: 0.0,
        ..MonitorConfig::default()
    };
    let mut monitor = CollisionMonitor::new(Kuka, config).unwrap();
    let rest = Kuka::gravity_wrench(&Q) + bias();
    monitor.tare([(&rest, &Q)]).unwrap();
    let capsules = Kuka::capsules(&Q);
    let (point, normal) = exposed_forearm_point(&capsules);
    let impact = contact(-normal * 100.0, point);
    let absorbed = Wrench::from_arrays([0.0, 0.0, 100.0], [75.0, 0.0, 0.0]);
    let mut during = None;
    for k in 0..200 {
        let t = 1.0 + k as f64 * 1e-3;
        let mut raw = rest;
        if (10..30).contains(&k) {
            raw = raw + impact - absorbed;
        } else if (30..70).contains(&k) {
            raw += absorbed * 0.5;
        }
        let status = monitor.update(t, &raw, &Q, &ZERO, &ZERO).unwrap();
        if k == 20 {
            assert!(status.in_contact);
            during = Some(status.compensated);
        }
    }
    assert!(!monitor.in_contact());
    let c = monitor.contact_impulse().expect("a contact happened");
    assert!(c.cleared);
    assert!(
        (c.start - 1.01).abs() < 1e-12,
        "starts with the impact: {}",
        c.start
    );
    assert!(
        (c.end - 1.069).abs() < 1e-9,
        "ends with the last loud sample: {}",
        c.end
    );
    // 20 samples of 1 ms of the impact; what was absorbed came back.
    let expected = impact * 0.02;
    let error = (c.impulse - expected).to_array();
    assert!(error.iter().all(|e| e.abs() < 1e-9), "{:?}", c.impulse);
    assert!(c.pose.iter().zip(Q).all(|(a, b)| (a - b).abs() < 1e-12));
    let estimate = locate_contact(&c.impulse, &capsules, 0.0).unwrap();
    assert_eq!(estimate.link, 3);
    assert!((estimate.point - point).norm() < 1e-9);
    // A sample during the impact points elsewhere.
    let from_one_sample = locate_contact(&during.unwrap(), &capsules, 0.0).unwrap();
    assert!((from_one_sample.point - point).norm() > 0.05);
}

#[test]
fn the_bias_follows_a_slow_drift_but_not_a_push() {
    // 0.1 N/s of drift on Fx for 5 min: 30 N, past the 20 N threshold.
    let drifting = |config: MonitorConfig| {
        let mut monitor = CollisionMonitor::new(Kuka, config).unwrap();
        let rest = Kuka::gravity_wrench(&Q) + bias();
        monitor.tare([(&rest, &Q)]).unwrap();
        let mut events = 0;
        for k in 0..300_000 {
            let t = k as f64 * 1e-3;
            let raw = rest + Wrench::from_arrays([0.1 * t, 0.0, 0.0], [0.0; 3]);
            events += usize::from(
                monitor
                    .update(t, &raw, &Q, &ZERO, &ZERO)
                    .unwrap()
                    .event
                    .is_some(),
            );
        }
        (monitor, events)
    };
    let (_, events) = drifting(MonitorConfig {
        bias_time_constant: 0.0,
        ..MonitorConfig::default()
    });
    assert_eq!(events, 1, "a fixed bias takes the drift for a contact");
    let (mut monitor, events) = drifting(MonitorConfig::default());
    assert_eq!(events, 0);
    // The bias lags the drift by its rate times the time constant: 6 N.
    let lag = 0.1 * 300.0 + bias().force[0] - monitor.bias().force[0];
    assert!((lag - 6.0).abs() < 0.1, "lag {lag}");
    // A push is still a push.
    let rest = Kuka::gravity_wrench(&Q) + bias() + Wrench::from_arrays([30.0, 0.0, 0.0], [0.0; 3]);
    let push = Wrench::from_arrays([0.0, 60.0, 0.0], [0.0; 3]);
    let raised = (0..20).any(|k| {
        let t = 300.0 + k as f64 * 1e-3;
        monitor
            .update(t, &(rest + push), &Q, &ZERO, &ZERO)
            .unwrap()
            .event
            .is_some()
    });
    assert!(raised);
}

#[test]
fn bad_samples_are_errors_and_change_nothing() {
    let mut monitor = tared();
    let raw = Kuka::gravity_wrench(&Q) + bias();
    monitor.update(0.0, &raw, &Q, &ZERO, &ZERO).unwrap();
    let nan = Wrench::from_arrays([f64::NAN, 0.0, 0.0], [0.0; 3]);
    assert!(matches!(
        monitor.update(0.001, &nan, &Q, &ZERO, &ZERO),
        Err(MonitorError::NonFinite(_))
    ));
    let mut bad_q = Q;
    bad_q[2] = f64::INFINITY;
    assert!(matches!(
        monitor.update(0.001, &raw, &bad_q, &ZERO, &ZERO),
        Err(MonitorError::NonFinite(_))
    ));
    assert!(matches!(
        monitor.update(0.0, &raw, &Q, &ZERO, &ZERO),
        Err(MonitorError::NotNewer { .. })
    ));
    // The refused samples changed nothing: the next good one is accepted as the next in line.
    assert!(monitor.update(0.001, &raw, &Q, &ZERO, &ZERO).is_ok());
    assert!(matches!(
        monitor.update(0.5, &raw, &Q, &ZERO, &ZERO),
        Err(MonitorError::Gap { .. })
    ));
    assert!(
        monitor.update(0.501, &raw, &Q, &ZERO, &ZERO).is_ok(),
        "a new run starts after a gap"
    );
    assert!(matches!(
        monitor.tare(std::iter::empty()),
        Err(MonitorError::NoTareSamples)
    ));
}

#[test]
fn settings_are_checked() {
    let bad = MonitorConfig {
        force_threshold: 0.0,
        ..MonitorConfig::default()
    };
    assert!(matches!(
        CollisionMonitor::new(Kuka, bad),
        Err(MonitorError::InvalidConfig(_))
    ));
    let bad = MonitorConfig {
        release_ratio: 1.5,
        ..MonitorConfig::default()
    };
    assert!(CollisionMonitor::new(Kuka, bad).is_err());
    let bad = MonitorConfig {
        debounce_samples: 0,
        ..MonitorConfig::default()
    };
    assert!(CollisionMonitor::new(Kuka, bad).is_err());
    let bad = MonitorConfig {
        bias_time_constant: -1.0,
        ..MonitorConfig::default()
    };
    assert!(CollisionMonitor::new(Kuka, bad).is_err());
    assert_eq!(Kuka.name(), "kuka_kr1000_titan");
}
