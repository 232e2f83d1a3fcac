//! The base momentum monitor on the KUKA driven by its own forward dynamics (the runtime
//! model, RK4 at 0.25 ms, a computed-torque controller's torque held over each 1 ms step), the
//! base sensor read as its mean over each step (integrated with the motion), with and without
//! an external force at a point of a link: contact-free the residual stays within the bound of
//! the trapezoidal rule on the gravity wrench; a contact is recovered as the first-order filter
//! of its wrench; refused inputs change nothing.

#[path = "support/kuka_motion.rs"]
mod kuka_motion;

use dh_dynamics::collision::Input;
use dh_dynamics::model::kinematics::point_in_sensor_frame;
use dh_dynamics::nalgebra::Vector3;
use dh_dynamics::{
    BaseMomentumConfig, BaseMomentumMonitor, Health, MonitorError, Payload, SensorSampling, Wrench,
};
use kuka_motion::{kuka, reference, simulate, trapezoid_bound, Push, Sampled, DT};

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");

/// Six figures for a message.
fn six(v: &[f64; 6]) -> String {
    let parts: Vec<String> = v.iter().map(|x| format!("{x:.2e}")).collect();
    format!("[{}]", parts.join(", "))
}

fn largest_per_axis(values: impl Iterator<Item = Wrench>) -> [f64; 6] {
    values.fold([0.0f64; 6], |m, w| {
        std::array::from_fn(|k| m[k].max(w.to_array()[k].abs()))
    })
}

/// A monitor tared at the motion's start. Its bias does not follow drift: that would take a
/// little of each step's estimate into the bias while the residual is below threshold.
fn monitor(payload: Payload) -> BaseMomentumMonitor<KukaKr1000Titan, 6> {
    let config = BaseMomentumConfig {
        bias_time_constant: 0.0,
        ..BaseMomentumConfig::default()
    };
    let mut monitor = BaseMomentumMonitor::new(KukaKr1000Titan, config).unwrap();
    monitor.set_payload(payload);
    let q = reference(0.0).0;
    let rest = KukaKr1000Titan::gravity_wrench_with_payload(&q, &payload);
    monitor.tare([(&rest, &q)]).unwrap();
    monitor
}

#[test]
fn contact_free_the_residual_stays_within_the_trapezoid_bound() {
    let payload = Payload::new(
        600.0,
        [0.1, -0.05, 0.25],
        [40.0, 50.0, 30.0, 2.0, -1.0, 3.0],
    )
    .unwrap();
    for carried in [Payload::NONE, payload] {
        let samples = simulate(2.0, &carried, None);
        let bound = trapezoid_bound(&samples, &carried);
        let mut m = monitor(carried);
        let mut residuals = Vec::new();
        let mut steps = Vec::new();
        for s in &samples {
            let status = m.update(s.t, &s.q, &s.qd, &s.sensor_mean).unwrap();
            assert!(status.event.is_none(), "a false alarm at {} s", s.t);
            residuals.push(status.residual);
            steps.push(status.step_estimate);
        }
        assert_eq!(m.health(), Health::Detecting);
        let worst = largest_per_axis(steps.into_iter());
        let filtered = largest_per_axis(residuals.into_iter());
        let dynamic = largest_per_axis(samples.windows(2).map(|w| {
            let h =
                |s: &Sampled| KukaKr1000Titan::base_momentum_with_payload(&s.q, &s.qd, &carried);
            h(&w[0]).rate_over(&h(&w[1]), DT)
        }));
        println!(
            "payload {} kg: step estimates up to {} (bound {}), residual up to {}, against a \
             dynamic base wrench of up to {dynamic:.0?}",
            carried.mass(),
            six(&worst),
            six(&bound),
            six(&filtered)
        );
        for k in 0..6 {
            // The bound, and what rounding adds: 1e-12 of the momentum's rate.
            let allowed = 1.05 * bound[k] + 1e-12 * dynamic[k] / DT;
            assert!(worst[k] <= allowed, "axis {k}: {} > {allowed}", worst[k]);
            assert!(filtered[k] <= allowed);
        }
        // The motion is not trivial: the base sees kilonewtons of dynamics.
        assert!(dynamic[0] > 500.0 && dynamic[5] > 500.0, "{dynamic:?}");
    }
}

#[test]
fn a_push_is_recovered_as_the_filtered_step_of_its_wrench() {
    let push = Push {
        link: 4,
        point: Vector3::new(0.1, -0.3, 0.2),
        force: Vector3::new(-120.0, 60.0, -80.0),
        from: 1.0005,
        until: 1.1505,
    };
    let samples = simulate(2.0, &Payload::NONE, Some(push));
    let bound = trapezoid_bound(&samples, &Payload::NONE);
    let mut m = monitor(Payload::NONE);
    let config = *m.config();
    // The first-order filter of the external wrench's true means, as the monitor filters.
    let mut expected = Wrench::ZERO;
    let a = config.gain * DT / (1.0 + config.gain * DT);
    // The push starts within a step: the share of it in that step's mean (about a half, as
    // the integration's stages see the start).
    let first = samples.iter().find(|s| s.t > push.from).unwrap();
    let started = first.external_mean.force.dot(&push.force) / push.force.norm_squared();
    assert!((started - 0.5).abs() < 0.1, "{started}");
    let mut events = Vec::new();
    let mut worst = [0.0f64; 6];
    for (k, s) in samples.iter().enumerate() {
        let status = m.update(s.t, &s.q, &s.qd, &s.sensor_mean).unwrap();
        if k > 0 {
            expected += (s.external_mean - expected) * a;
        }
        let off = (status.residual - expected).to_array();
        for i in 0..6 {
            worst[i] = worst[i].max(off[i].abs());
        }
        // The force part of a force fixed in {S} follows the filter's step exactly: the push
        // starts within a step (`started` of the force in that step's mean), then n - 1 full
        // steps.
        let n = ((s.t - push.from) / DT).ceil();
        if s.t > push.from && s.t <= push.until {
            let share = 1.0 - (1.0 - a * started) * (1.0 - a).powf(n - 1.0);
            let force = status.residual.force;
            let off = (force - push.force * share).norm();
            assert!(
                off < 1e-6 * push.force.norm(),
                "{} s: {force:?} against {share} of the force",
                s.t
            );
        }
        events.extend(status.event);
    }
    println!(
        "residual against the filtered external wrench: {} (bound {})",
        six(&worst),
        six(&bound)
    );
    for i in 0..6 {
        assert!(worst[i] <= 1.05 * bound[i] + 1e-6, "axis {i}: {}", worst[i]);
    }
    // Raised once, within the debounce of the residual passing the threshold (20 N on fx: at
    // 120 N it passes after n samples with 1 - (1 - a)^n > 1/6, n = 4).
    assert_eq!(events.len(), 1, "{events:?}");
    let event = events[0];
    assert!(
        event.onset > push.from && event.onset <= push.from + 0.005,
        "{event:?}"
    );
    assert!(event.time - event.onset < 0.0035);
    // Cleared after the push ends; its impulse is the push's (the lead-in reaches back before
    // its start): the force times its 0.15 s, and a line of action through the point the push
    // acted at, which moves meanwhile.
    assert!(!m.in_contact());
    let contact = m.contact_impulse().expect("the contact's impulse");
    assert!(contact.cleared);
    let impulse = push.force * (push.until - push.from);
    assert!(
        (contact.impulse.force - impulse).norm() < 1e-6 * impulse.norm(),
        "{:?} vs {impulse:?}",
        contact.impulse.force
    );
    let q_mid = samples.iter().find(|s| s.t >= push.from + 0.075).unwrap().q;
    let at = point_in_sensor_frame(&kuka(), &q_mid, push.link, &push.point);
    let (f, moment) = (contact.impulse.force, contact.impulse.moment);
    // The line's point nearest the origin, and the contact point's distance from the line.
    let on_line = f.cross(&moment) / f.norm_squared();
    let apart = (at - on_line).cross(&f.normalize()).norm();
    let place = |t: f64| {
        let q = samples.iter().find(|s| s.t >= t).unwrap().q;
        point_in_sensor_frame(&kuka(), &q, push.link, &push.point)
    };
    let travel = (place(push.until) - place(push.from)).norm();
    println!(
        "impulse's line of action {:.1} mm from the push's point at mid-push (it travels {:.0} mm \
         during the push)",
        apart * 1e3,
        travel * 1e3
    );
    assert!(apart < 0.005, "{apart} m");
}

#[test]
fn the_payload_enters_the_balance() {
    let payload = Payload::new(800.0, [0.0, 0.1, 0.3], [60.0, 60.0, 40.0, 0.0, 0.0, 0.0]).unwrap();
    let samples = simulate(0.5, &payload, None);
    // Watched without the payload, its weight and inertia are an external wrench: the tare at
    // rest took the weight's first instant into the bias, the motion shows the rest.
    let mut blind = monitor(Payload::NONE);
    let q = reference(0.0).0;
    let rest = KukaKr1000Titan::gravity_wrench_with_payload(&q, &payload);
    blind.tare([(&rest, &q)]).unwrap();
    let mut seen = 0.0f64;
    for s in &samples {
        let status = blind.update(s.t, &s.q, &s.qd, &s.sensor_mean).unwrap();
        seen = seen.max(status.residual.moment.norm());
    }
    assert!(seen > 1000.0, "{seen}");
}

#[test]
fn bad_inputs_are_errors_that_change_nothing() {
    let bad = BaseMomentumConfig {
        gain: 0.0,
        ..BaseMomentumConfig::default()
    };
    assert_eq!(
        BaseMomentumMonitor::new(KukaKr1000Titan, bad).err(),
        Some(MonitorError::InvalidConfig("gain must be > 0"))
    );
    let mut m = BaseMomentumMonitor::new(KukaKr1000Titan, BaseMomentumConfig::default()).unwrap();
    assert_eq!(m.health(), Health::NotTared);
    assert_eq!(m.tare([]), Err(MonitorError::NoTareSamples));
    let samples = simulate(0.05, &Payload::NONE, None);
    let q0 = samples[0].q;
    m.tare([(&KukaKr1000Titan::gravity_wrench(&q0), &q0)])
        .unwrap();
    assert_eq!(m.health(), Health::WaitingForSamples);
    for s in &samples[..20] {
        m.update(s.t, &s.q, &s.qd, &s.sensor_mean).unwrap();
    }
    let before = (m.residual(), m.bias());
    let s = &samples[20];
    let mut nan_q = s.q;
    nan_q[2] = f64::NAN;
    let mut fast = s.qd;
    fast[0] = 1e3;
    let mut huge = s.sensor_mean;
    huge.force.z = 1e9;
    let nan_reading = Wrench::from_array([f64::NAN; 6]);
    let refused = [
        (
            m.update(f64::NAN, &s.q, &s.qd, &s.sensor_mean),
            MonitorError::NonFinite(Input::Time),
        ),
        (
            m.update(s.t, &nan_q, &s.qd, &s.sensor_mean),
            MonitorError::NonFinite(Input::Position),
        ),
        (
            m.update(s.t, &s.q, &fast, &s.sensor_mean),
            MonitorError::Implausible {
                input: Input::Velocity,
                value: 1e3,
                limit: 1e2,
            },
        ),
        (
            m.update(s.t, &s.q, &s.qd, &nan_reading),
            MonitorError::NonFinite(Input::Wrench),
        ),
        (
            m.update(s.t, &s.q, &s.qd, &huge),
            MonitorError::Implausible {
                input: Input::Wrench,
                value: 1e9,
                limit: 1e7,
            },
        ),
        (
            m.update(samples[10].t, &s.q, &s.qd, &s.sensor_mean),
            MonitorError::NotNewer {
                last: samples[19].t,
                now: samples[10].t,
            },
        ),
    ];
    for (k, (result, expected)) in refused.into_iter().enumerate() {
        assert_eq!(result, Err(expected), "case {k}");
        assert_eq!(
            (m.residual(), m.bias()),
            before,
            "case {k} changed the state"
        );
    }
    assert_eq!(m.health(), Health::Refusing { consecutive: 6 });
    // A lone stamp far ahead is refused and forgotten; the next sample in line is taken.
    assert!(matches!(
        m.update(s.t + 1.0, &s.q, &s.qd, &s.sensor_mean),
        Err(MonitorError::Gap { .. })
    ));
    m.update(s.t, &s.q, &s.qd, &s.sensor_mean).unwrap();
    assert_eq!(m.health(), Health::Detecting);
}

/// Readings at the sample's instant (just after its torque is applied, as a simulated sensor
/// reads), integrated by the trapezoidal rule: with the torque held over each step the wrench
/// jumps at every sample, and the rule takes half of each jump for the step before it. The
/// step estimates differ from the period means' by that half jump, to dt^2/12 of the wrench's
/// second derivative within the step.
#[test]
fn instantaneous_readings_cost_half_the_jump_at_each_sample() {
    let samples = simulate(1.0, &Payload::NONE, None);
    let run = |sampling: SensorSampling, reading: &dyn Fn(&Sampled) -> Wrench| -> Vec<Wrench> {
        // The bias kept at zero: following drift it would take up part of the half jumps.
        let config = BaseMomentumConfig {
            sampling,
            bias_time_constant: 0.0,
            ..BaseMomentumConfig::default()
        };
        let mut m = BaseMomentumMonitor::new(KukaKr1000Titan, config).unwrap();
        (samples.iter())
            .map(|s| {
                m.update(s.t, &s.q, &s.qd, &reading(s))
                    .unwrap()
                    .step_estimate
            })
            .collect()
    };
    let means = run(SensorSampling::PeriodMean, &|s| s.sensor_mean);
    let instants = run(SensorSampling::Instant, &|s| s.sensor_instant);
    let size = |w: Wrench| w.force.norm().max(w.moment.norm());
    let (mut half_jump, mut curvature, mut off) = (0.0f64, 0.0f64, 0.0f64);
    for k in 2..samples.len() {
        let (before, now) = (&samples[k - 1], &samples[k]);
        let jump = now.sensor_instant - now.sensor_before_switch;
        // The trapezoidal rule's own error on the wrench's true values at the step's ends.
        let rule = (before.sensor_instant + now.sensor_before_switch) * 0.5 - now.sensor_mean;
        let cost = instants[k] - means[k];
        off = off.max(size(cost - jump * 0.5 - rule));
        (half_jump, curvature) = (half_jump.max(size(jump * 0.5)), curvature.max(size(rule)));
    }
    println!(
        "instantaneous readings: half the jump at a sample up to {half_jump:.2}, the rule's own \
         error up to {curvature:.3} (N, N*m); together they are the cost to {off:.1e}"
    );
    assert!(off < 1e-6, "{off}");
    // On this motion the jump is what instantaneous readings cost.
    assert!(half_jump > 5.0 && curvature < 0.05 * half_jump);
}

/// The residuals and step estimates of a monitor fed the samples' times and sensor means with
/// `q` and `qd` as given (the bias at zero).
fn observe_with(
    samples: &[Sampled],
    q: &[[f64; 6]],
    qd: &[[f64; 6]],
) -> (Vec<Wrench>, Vec<Wrench>) {
    let config = BaseMomentumConfig {
        bias_time_constant: 0.0,
        ..BaseMomentumConfig::default()
    };
    let mut m = BaseMomentumMonitor::new(KukaKr1000Titan, config).unwrap();
    let (mut residuals, mut steps) = (Vec::new(), Vec::new());
    for ((s, q), qd) in samples.iter().zip(q).zip(qd) {
        let status = m.update(s.t, q, qd, &s.sensor_mean).unwrap();
        residuals.push(status.residual);
        steps.push(status.step_estimate);
    }
    (residuals, steps)
}

fn rms_per_axis(values: &[Wrench]) -> [f64; 6] {
    let n = values.len() as f64;
    std::array::from_fn(|k| (values.iter().map(|w| w[k] * w[k]).sum::<f64>() / n).sqrt())
}

/// The velocity the monitor needs, from encoder positions: the backward difference lags half
/// a step (the step estimates carry -dt/2 times the rate of change of A(q) qdd, A the momentum
/// per unit of joint velocity, to first order); the central difference one sample late does
/// not; the quantisation of motor encoders behind the gears (2^20 counts a motor turn, 150:1)
/// gives the residual noise of sqrt(2) K |A| sigma_q / dt per axis (sigma_q the positions' error,
/// the resolution over sqrt(12)), the module documentation's bandwidth rule.
#[test]
fn velocities_from_encoder_differences() {
    let samples = simulate(1.0, &Payload::NONE, None);
    let n = samples.len();
    let exact: Vec<[f64; 6]> = samples.iter().map(|s| s.q).collect();
    let difference = |q: &[[f64; 6]], k: usize| -> [f64; 6] {
        std::array::from_fn(|i| (q[k][i] - q[k - 1][i]) / DT)
    };
    let backward: Vec<[f64; 6]> = (0..n)
        .map(|k| {
            if k == 0 {
                samples[0].qd
            } else {
                difference(&exact, k)
            }
        })
        .collect();
    let central: Vec<[f64; 6]> = (0..n)
        .map(|k| match k {
            0 => samples[0].qd,
            _ if k + 1 == n => samples[k].qd,
            _ => std::array::from_fn(|i| (exact[k + 1][i] - exact[k - 1][i]) / (2.0 * DT)),
        })
        .collect();
    let resolution = std::f64::consts::TAU / (1u64 << 20) as f64 / 150.0;
    let quantised: Vec<[f64; 6]> = (exact.iter())
        .map(|q| q.map(|v| (v / resolution).round() * resolution))
        .collect();
    let quantised_backward: Vec<[f64; 6]> = (0..n)
        .map(|k| {
            if k == 0 {
                samples[0].qd
            } else {
                difference(&quantised, k)
            }
        })
        .collect();
    let (lagging, lag_steps) = observe_with(&samples, &exact, &backward);
    let (centred, _) = observe_with(&samples, &exact, &central);
    let (noisy, _) = observe_with(&samples, &quantised, &quantised_backward);
    let settled = 50..n - 1;

    // The lag, to first order: the momentum's error -dt/2 A(q_k) qdd over the step.
    let error = |k: usize| -> dh_dynamics::Momentum {
        let mean_qdd: [f64; 6] =
            std::array::from_fn(|i| (samples[k].qd[i] - samples[k - 1].qd[i]) / DT);
        KukaKr1000Titan::base_momentum(&samples[k].q, &mean_qdd.map(|a| -a * DT / 2.0))
    };
    let (mut predicted, mut off) = ([0.0f64; 6], [0.0f64; 6]);
    for k in settled.clone() {
        let p = error(k - 1).rate_over(&error(k), DT).to_array();
        let measured = lag_steps[k].to_array();
        for i in 0..6 {
            predicted[i] = predicted[i].max(p[i].abs());
            off[i] = off[i].max((measured[i] - p[i]).abs());
        }
    }
    let largest = |w: &[Wrench]| largest_per_axis(w[settled.clone()].iter().copied());
    println!(
        "backward differences: residual up to {} (the lag's first-order prediction of the step \
         estimates up to {}, off by {}); central differences one sample late: {}",
        six(&largest(&lagging)),
        six(&predicted),
        six(&off),
        six(&largest(&centred))
    );
    for i in 0..6 {
        assert!(
            off[i] <= 0.1 * predicted[i] + 0.01,
            "axis {i}: {} of {}",
            off[i],
            predicted[i]
        );
        assert!(
            largest(&centred)[i] <= 0.05 * largest(&lagging)[i] + 0.01,
            "axis {i}"
        );
    }

    // The quantisation's noise: what it adds to the lagging residual, against the rule.
    let added: Vec<Wrench> = settled.clone().map(|k| noisy[k] - lagging[k]).collect();
    let measured = rms_per_axis(&added);
    let a =
        BaseMomentumConfig::default().gain * DT / (1.0 + BaseMomentumConfig::default().gain * DT);
    let sigma_q = resolution / 12f64.sqrt();
    let mut rule = [0.0f64; 6];
    for k in settled.clone() {
        // A's rows: the momentum of a unit velocity of each joint.
        let columns: Vec<[f64; 6]> = (0..6)
            .map(|j| {
                let mut unit = [0.0; 6];
                unit[j] = 1.0;
                KukaKr1000Titan::base_momentum(&samples[k].q, &unit).to_array()
            })
            .collect();
        for (i, r) in rule.iter_mut().enumerate() {
            *r += columns.iter().map(|c| c[i] * c[i]).sum::<f64>();
        }
    }
    let rule = rule.map(|s| (2.0 * s / settled.len() as f64).sqrt() * a / DT * sigma_q / DT);
    println!(
        "encoders of {resolution:.1e} rad at the joint, backward differences, K = 50/s: residual \
         noise {} RMS, the rule {}",
        six(&measured),
        six(&rule)
    );
    for i in 0..6 {
        assert!(
            measured[i] > 0.7 * rule[i] && measured[i] < 1.3 * rule[i],
            "axis {i}: {} against {}",
            measured[i],
            rule[i]
        );
    }
}
