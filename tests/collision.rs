//! The collision monitor and contact localisation on the KUKA, with hand-made sensor data.

use dh_dynamics::{
    locate_contact, Axis, CollisionMonitor, MonitorConfig, MonitorError, RobotDynamics, Wrench,
};
use nalgebra::Vector3;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");

type Kuka = KukaKr1000Titan;
const Q: [f64; 6] = [0.3, -0.4, 0.6, 0.2, 0.5, -0.3];
const ZERO: [f64; 6] = [0.0; 6];

fn bias() -> Wrench {
    Wrench::from_arrays([12.0, -7.0, 30.0], [3.0, -2.0, 1.0])
}

fn tared() -> CollisionMonitor<Kuka, 6> {
    let mut monitor = CollisionMonitor::<Kuka, 6>::new(MonitorConfig::default()).unwrap();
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
fn a_push_raises_one_event_after_the_debounce_and_clears_with_hysteresis() {
    let mut monitor = tared();
    let capsules = Kuka::capsules(&Q);
    let forearm = capsules[3].unwrap();
    // A point on the forearm's surface and a push into it.
    let (a, b) = (Vector3::from(forearm.from), Vector3::from(forearm.to));
    let axis = (b - a).normalize();
    let side = axis.cross(&Vector3::z()).normalize();
    let up = axis.cross(&side);
    // A side of the forearm that a pusher can reach: the approach path (the line outside the
    // contact, sampled) keeps clear of every other link's capsule.
    let clear = |point: Vector3<f64>, normal: Vector3<f64>| {
        (1..400).all(|k| {
            let x = point + normal * (k as f64 * 0.01);
            capsules
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != 3)
                .all(|(_, c)| {
                    let c = c.unwrap();
                    let (p, q) = (Vector3::from(c.from), Vector3::from(c.to));
                    let t = ((x - p).dot(&(q - p)) / (q - p).norm_squared()).clamp(0.0, 1.0);
                    (x - (p + (q - p) * t)).norm() > c.radius
                })
        })
    };
    let (point, normal) = (0..24)
        .map(|k| {
            let phi = k as f64 * std::f64::consts::TAU / 24.0;
            let normal = side * phi.cos() + up * phi.sin();
            (a + (b - a) * 0.7 + normal * forearm.radius, normal)
        })
        .find(|(p, n)| clear(*p, *n))
        .expect("some side of the forearm is exposed");
    let push = -normal * 100.0;
    let config = *monitor.config();
    let mut events = Vec::new();
    for k in 0..400 {
        let t = k as f64 * 1e-3;
        let touching = (100..200).contains(&k);
        let mut raw = Kuka::gravity_wrench(&Q) + bias();
        if touching {
            raw = raw + contact(push, point);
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
        CollisionMonitor::<Kuka, 6>::new(bad),
        Err(MonitorError::InvalidConfig(_))
    ));
    let bad = MonitorConfig {
        release_ratio: 1.5,
        ..MonitorConfig::default()
    };
    assert!(CollisionMonitor::<Kuka, 6>::new(bad).is_err());
    let bad = MonitorConfig {
        debounce_samples: 0,
        ..MonitorConfig::default()
    };
    assert!(CollisionMonitor::<Kuka, 6>::new(bad).is_err());
    assert_eq!(<Kuka as RobotDynamics<6>>::NAME, "kuka_kr1000_titan");
}
