//! No sample can blind the monitor: absurd, overflowing, non-finite and out-of-order samples
//! are errors that change nothing, and afterwards a 200 N push on sane samples is raised.

use dh_dynamics::collision::{Health, Input, Limits, Stage};
use dh_dynamics::{CollisionMonitor, MonitorConfig, MonitorError, RobotDynamics, Wrench};
use proptest::prelude::*;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");

const Q: [f64; 6] = [0.3, -0.4, 0.6, 0.2, 0.5, -0.3];
const ZERO: [f64; 6] = [0.0; 6];
const DT: f64 = 1e-3;

fn at_rest() -> Wrench {
    KukaKr1000Titan.gravity_wrench(&Q) + Wrench::from_arrays([12.0, -7.0, 30.0], [3.0, -2.0, 1.0])
}

fn tared(config: MonitorConfig) -> CollisionMonitor<KukaKr1000Titan, 6> {
    let mut monitor = CollisionMonitor::new(KukaKr1000Titan, config).unwrap();
    monitor.tare([(&at_rest(), &Q)]).unwrap();
    monitor
}

/// 300 ms of sane samples at rest from `t`, then a 200 N push for 100 ms: whether it is raised.
/// The first sample may be refused as a gap (it restarts the filter); no other.
fn raises_a_push_after(monitor: &mut CollisionMonitor<KukaKr1000Titan, 6>, t: f64) -> bool {
    let push = Wrench::from_arrays([200.0, 0.0, 0.0], [0.0, 300.0, 0.0]);
    let mut raised = false;
    if let Err(error) = monitor.update(t, &at_rest(), &Q, &ZERO, &ZERO) {
        assert!(matches!(error, MonitorError::Gap { .. }), "{error:?}");
    }
    for k in 1..=400 {
        let raw = if k > 300 { at_rest() + push } else { at_rest() };
        let status = monitor
            .update(t + k as f64 * DT, &raw, &Q, &ZERO, &ZERO)
            .expect("sane samples are accepted");
        if k == 300 {
            assert_eq!(monitor.health(), Health::Detecting);
            assert!(
                !status.in_contact,
                "still in contact after 300 quiet samples"
            );
        }
        raised |= k > 300 && status.event.is_some();
    }
    raised
}

#[test]
fn the_reported_repros_are_refused_and_change_nothing() {
    let mut monitor = tared(MonitorConfig::default());
    assert_eq!(monitor.health(), Health::WaitingForSamples);
    for k in 0..5 {
        monitor
            .update(k as f64 * DT, &at_rest(), &Q, &ZERO, &ZERO)
            .unwrap();
    }
    let (bias, health) = (monitor.bias(), monitor.health());
    // qd[1] = 1e155: was Ok(NaN) and a NaN bias.
    let mut qd = ZERO;
    qd[1] = 1e155;
    let error = monitor
        .update(5.0 * DT, &at_rest(), &Q, &qd, &ZERO)
        .unwrap_err();
    assert!(
        matches!(
            error,
            MonitorError::Implausible {
                input: Input::Velocity,
                ..
            }
        ),
        "{error:?}"
    );
    assert_eq!(monitor.health(), Health::Refusing { consecutive: 1 });
    // A raw Fx of +1.7e308 then -1.7e308.
    for fx in [1.7e308, -1.7e308] {
        let raw = at_rest() + Wrench::from_arrays([fx, 0.0, 0.0], [0.0; 3]);
        let error = monitor
            .update(6.0 * DT, &raw, &Q, &ZERO, &ZERO)
            .unwrap_err();
        assert!(matches!(
            error,
            MonitorError::Implausible {
                input: Input::Wrench,
                ..
            }
        ));
    }
    assert_eq!(monitor.bias(), bias);
    assert_eq!(health, Health::Detecting);
    assert!(raises_a_push_after(&mut monitor, 6.0 * DT));
    // `tare` over samples of 1.7e308: refused whole, the bias unchanged.
    let before = monitor.bias();
    let huge = Wrench::from_arrays([1.7e308; 3], [1.7e308; 3]);
    assert!(monitor.tare([(&huge, &Q), (&huge, &Q)]).is_err());
    assert_eq!(monitor.bias(), before);
}

#[test]
fn an_overflow_inside_is_refused_even_when_the_inputs_are_allowed() {
    // Limits opened wide: the inputs pass, the compensation overflows.
    let config = MonitorConfig {
        limits: Limits {
            velocity: 1e300,
            ..Limits::default()
        },
        ..MonitorConfig::default()
    };
    let mut monitor = tared(config);
    monitor.update(0.0, &at_rest(), &Q, &ZERO, &ZERO).unwrap();
    let mut qd = ZERO;
    qd[1] = 1e155;
    let error = monitor.update(DT, &at_rest(), &Q, &qd, &ZERO).unwrap_err();
    assert_eq!(error, MonitorError::NonFiniteResult(Stage::Compensation));
    assert!(monitor.bias().is_finite());
    assert!(raises_a_push_after(&mut monitor, DT));
}

#[test]
fn health_follows_tare_samples_and_refusals() {
    let mut monitor = CollisionMonitor::new(KukaKr1000Titan, MonitorConfig::default()).unwrap();
    assert_eq!(monitor.health(), Health::NotTared);
    monitor.tare([(&at_rest(), &Q)]).unwrap();
    assert_eq!(monitor.health(), Health::WaitingForSamples);
    monitor.update(0.0, &at_rest(), &Q, &ZERO, &ZERO).unwrap();
    assert_eq!(monitor.health(), Health::Detecting);
    let nan = Wrench::from_arrays([f64::NAN, 0.0, 0.0], [0.0; 3]);
    for consecutive in 1..=3 {
        assert!(monitor.update(DT, &nan, &Q, &ZERO, &ZERO).is_err());
        assert_eq!(monitor.health(), Health::Refusing { consecutive });
    }
    monitor.update(DT, &at_rest(), &Q, &ZERO, &ZERO).unwrap();
    assert_eq!(monitor.health(), Health::Detecting);
    // A gap restarts the filter: waiting for the next sample.
    assert!(matches!(
        monitor.update(1.0, &at_rest(), &Q, &ZERO, &ZERO),
        Err(MonitorError::Gap { .. })
    ));
    monitor
        .update(1.0 + DT, &at_rest(), &Q, &ZERO, &ZERO)
        .unwrap();
    assert_eq!(monitor.health(), Health::Detecting);
}

/// One adversarial sample: a time step and what is wrong with it.
#[derive(Clone, Debug)]
enum Sample {
    Sane {
        dt: f64,
    },
    /// A huge, tiny or non-finite value in one input (0 time, 1 wrench, 2 q, 3 qd, 4 qdd).
    Odd {
        dt: f64,
        input: usize,
        component: usize,
        value: f64,
    },
    /// Plausible but large joint motion: a big (finite) compensation and a false contact.
    Fast {
        dt: f64,
        qd: f64,
        qdd: f64,
    },
    /// Back in time, or a repeat.
    Stale {
        back: f64,
    },
    /// Past the gap limit.
    Late,
    Tare,
}

fn sample() -> impl Strategy<Value = Sample> {
    let value = prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(1.7e308),
        Just(-1.7e308),
        Just(1e155),
        Just(1e-300),
        Just(-1e-310),
        Just(1e30),
    ];
    prop_oneof![
        (0.0..2e-3f64).prop_map(|dt| Sample::Sane { dt }),
        (0.0..2e-3f64, 0..5usize, 0..6usize, value).prop_map(|(dt, input, component, value)| {
            Sample::Odd {
                dt,
                input,
                component,
                value,
            }
        }),
        (1e-4..2e-3f64, -90.0..90.0f64, -9e3..9e3f64).prop_map(|(dt, qd, qdd)| Sample::Fast {
            dt,
            qd,
            qdd
        }),
        (0.0..1.0f64).prop_map(|back| Sample::Stale { back }),
        Just(Sample::Late),
        Just(Sample::Tare),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn no_sequence_of_samples_blinds_the_monitor(samples in prop::collection::vec(sample(), 1..40)) {
        let mut monitor = tared(MonitorConfig::default());
        // `t`: where the next sample's stamp is taken from; `latest`: the latest plausible
        // stamp sent, which the monitor may have accepted even where a gap moved `t` back.
        let mut t = 0.0f64;
        let mut latest = 0.0f64;
        for s in &samples {
            let (mut raw, mut q, mut qd, mut qdd) = (at_rest(), Q, ZERO, ZERO);
            let time = match *s {
                Sample::Sane { dt } => t + dt,
                Sample::Odd { dt, input, component, value } => {
                    match input {
                        0 => {}
                        1 => raw[component] = value,
                        2 => q[component] = value,
                        3 => qd[component] = value,
                        _ => qdd[component] = value,
                    }
                    if input == 0 { value } else { t + dt }
                }
                Sample::Fast { dt, qd: v, qdd: a } => {
                    qd = [v; 6];
                    qdd = [a; 6];
                    t + dt
                }
                Sample::Stale { back } => t - back,
                Sample::Late => t + 1.0,
                Sample::Tare => {
                    let _ = monitor.tare([(&at_rest(), &Q)]);
                    continue;
                }
            };
            let before = monitor.bias();
            match monitor.update(time, &raw, &q, &qd, &qdd) {
                Ok(status) => {
                    prop_assert!(status.compensated.is_finite() && status.threshold.is_finite());
                    t = time;
                    latest = latest.max(time);
                }
                Err(MonitorError::Gap { .. }) => {
                    t = time;
                    latest = latest.max(time);
                }
                Err(_) => prop_assert_eq!(monitor.bias(), before),
            }
            prop_assert!(monitor.bias().is_finite());
        }
        prop_assert!(raises_a_push_after(&mut monitor, latest.max(t) + 1.0));
    }
}

/// A stale or a future-stamped sample in the middle of a contact is refused and changes
/// nothing: the contact and its impulse go on, and the contact is not raised a second time.
/// Only a sample that continues from such a one (a real gap) starts over.
#[test]
fn a_lone_stale_or_future_sample_changes_nothing() {
    let mut monitor = tared(MonitorConfig::default());
    let push = Wrench::from_arrays([200.0, 0.0, 0.0], [0.0, 300.0, 0.0]);
    let mut raised = 0;
    let mut t = 0.0;
    for k in 0..150 {
        t = k as f64 * DT;
        let raw = if k >= 50 { at_rest() + push } else { at_rest() };
        let status = monitor.update(t, &raw, &Q, &ZERO, &ZERO).unwrap();
        raised += usize::from(status.event.is_some());
        if k == 120 {
            assert!(monitor.in_contact());
            let impulse = monitor.contact_impulse();
            for outlier in [t - 0.020, t + 1.0] {
                assert!(matches!(
                    monitor.update(outlier, &raw, &Q, &ZERO, &ZERO),
                    Err(MonitorError::Gap { .. })
                ));
                assert!(monitor.in_contact());
                assert_eq!(monitor.contact_impulse(), impulse);
                assert_eq!(monitor.health(), Health::Detecting);
            }
        }
    }
    assert_eq!(raised, 1, "the contact was raised once");
    assert!(monitor.in_contact());
    // A real gap: the sample after it continues from it, and the monitor starts over there.
    let raw = at_rest() + push;
    assert!(matches!(
        monitor.update(t + 1.0, &raw, &Q, &ZERO, &ZERO),
        Err(MonitorError::Gap { .. })
    ));
    monitor
        .update(t + 1.0 + DT, &raw, &Q, &ZERO, &ZERO)
        .unwrap();
    assert!(!monitor.in_contact(), "a new run after the gap");
}
