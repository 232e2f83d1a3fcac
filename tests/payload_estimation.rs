//! The payload estimator on the KUKA: samples made by the generated code with a known payload
//! attached (`base_wrench_with_payload`, checked against Pinocchio and MuJoCo in
//! tests/payload.rs) plus Gaussian sensor noise, estimated back through the regressor.

use dh_dynamics::{
    EstimatorConfig, EstimatorError, Payload, PayloadEstimator, RobotDynamics, Wrench,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");

const NOISE: f64 = 5.0;

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    // Box-Muller.
    let (u, v): (f64, f64) = (rng.random_range(1e-12..1.0), rng.random());
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

fn noisy(rng: &mut ChaCha8Rng, w: Wrench) -> Wrench {
    let noise: [f64; 6] = std::array::from_fn(|_| NOISE * gaussian(rng));
    w + Wrench::from(noise)
}

/// 800 kg, 300 mm off the flange, a rotated box (products of inertia).
fn carried() -> Payload {
    Payload::new(
        800.0,
        [0.12, -0.18, 0.3],
        [95.0, 80.0, 60.0, 6.0, -4.0, 3.0],
    )
    .unwrap()
}

/// A production-like motion: each joint swings on its own period, 2 s at 1 kHz.
fn motion(t: f64) -> ([f64; 6], [f64; 6], [f64; 6]) {
    let amplitude = [0.9, 0.4, 0.5, 1.2, 0.8, 1.5];
    let period = [2.0, 2.6, 1.8, 1.4, 1.2, 1.0];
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

#[test]
fn two_seconds_of_motion_give_mass_and_centre_of_mass() {
    let robot = KukaKr1000Titan;
    let truth = carried();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut estimator = PayloadEstimator::new(EstimatorConfig::KR1000, &Payload::NONE).unwrap();
    for k in 0..2000 {
        let (q, qd, qdd) = motion(k as f64 * 1e-3);
        let reading = noisy(
            &mut rng,
            robot.base_wrench_with_payload(&q, &qd, &qdd, &truth),
        );
        estimator.observe(&robot, &q, &qd, &qdd, &reading).unwrap();
    }
    let estimate = estimator.estimate().unwrap();
    let mass_error = (estimate.payload.mass() - truth.mass()) / truth.mass();
    let com_error = (estimate.payload.com() - truth.com()).norm();
    println!(
        "motion: mass {:.3} kg ({:+.4} %), COM error {:.2} mm, mass sd {:.3} kg, COM sd {:?} mm",
        estimate.payload.mass(),
        100.0 * mass_error,
        1e3 * com_error,
        estimate.standard_deviation[0],
        estimate.com_standard_deviation.map(|s| 1e3 * s)
    );
    // The estimator's goals: 0.5 % and 5 mm after 2 s of motion.
    assert!(mass_error.abs() < 0.005, "{mass_error}");
    assert!(com_error < 0.005, "{com_error}");
    // The uncertainties are honest: every parameter within four standard deviations.
    let (p, e) = (truth.parameters(), estimate.payload.parameters());
    for k in 0..10 {
        assert!(
            (e[k] - p[k]).abs() < 4.0 * estimate.standard_deviation[k],
            "parameter {k}: {} vs {} (sd {})",
            e[k],
            p[k],
            estimate.standard_deviation[k]
        );
    }
    assert_eq!(estimate.samples, 2000);
}

#[test]
fn static_poses_give_mass_and_centre_of_mass_but_not_inertia() {
    let robot = KukaKr1000Titan;
    let truth = carried();
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut estimator = PayloadEstimator::new(EstimatorConfig::KR1000, &Payload::NONE).unwrap();
    // Four poses that turn the flange differently against gravity, 250 samples each.
    let poses = [
        [0.0, -0.5, 0.8, 0.0, 0.6, 0.0],
        [0.3, -0.4, 0.7, 1.2, -0.9, 0.4],
        [-0.5, -0.7, 1.0, -1.0, 1.3, 2.0],
        [1.0, -0.3, 0.5, 0.4, 0.2, -1.5],
    ];
    for q in poses {
        for _ in 0..250 {
            let reading = noisy(&mut rng, robot.gravity_wrench_with_payload(&q, &truth));
            estimator
                .observe(&robot, &q, &[0.0; 6], &[0.0; 6], &reading)
                .unwrap();
        }
    }
    let estimate = estimator.estimate().unwrap();
    let mass_error = (estimate.payload.mass() - truth.mass()) / truth.mass();
    let com_error = (estimate.payload.com() - truth.com()).norm();
    println!(
        "static: mass {:+.4} %, COM error {:.2} mm, inertia sd {:?}",
        100.0 * mass_error,
        1e3 * com_error,
        &estimate.standard_deviation[4..]
    );
    assert!(mass_error.abs() < 0.005 && com_error < 0.005);
    // At rest the inertia is not seen: it keeps the prior's spread.
    let prior_spread = 1000.0 * 0.5 * 0.5;
    assert!(estimate.standard_deviation[4..]
        .iter()
        .all(|&s| s > 0.5 * prior_spread));
    assert!(estimate.standard_deviation[0] < 1.0);
}

#[test]
fn the_estimate_is_physically_possible_even_when_least_squares_is_not() {
    // Nothing carried and few, noisy static samples: least squares lands on a negative mass or
    // an impossible inertia about as often as not; the estimate never does.
    let robot = KukaKr1000Titan;
    let mut constrained = 0;
    for seed in 0..20 {
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        let mut estimator = PayloadEstimator::new(EstimatorConfig::KR1000, &Payload::NONE).unwrap();
        let q = [0.2, -0.5, 0.8, 0.3, 0.6, 0.1];
        for _ in 0..20 {
            let reading = noisy(&mut rng, robot.gravity_wrench(&q));
            estimator
                .observe(&robot, &q, &[0.0; 6], &[0.0; 6], &reading)
                .unwrap();
        }
        let estimate = estimator.estimate().unwrap();
        constrained += usize::from(estimate.constrained);
        let p = estimate.payload;
        // Payload::new's rule holds: it accepts what the estimate holds.
        let [xx, yy, zz, xy, xz, yz] = {
            let i = p.inertia_about_com();
            [
                i[(0, 0)],
                i[(1, 1)],
                i[(2, 2)],
                i[(0, 1)],
                i[(0, 2)],
                i[(1, 2)],
            ]
        };
        let com = p.com();
        assert!(Payload::new(p.mass(), [com.x, com.y, com.z], [xx, yy, zz, xy, xz, yz]).is_ok());
        assert!(p.mass() >= 0.0 && p.mass() < 5.0, "{}", p.mass());
    }
    assert!(
        constrained > 0,
        "the constraint never acted: the test shows nothing"
    );
}

#[test]
fn bad_samples_are_refused_and_change_nothing() {
    let robot = KukaKr1000Titan;
    let mut estimator = PayloadEstimator::new(EstimatorConfig::KR1000, &Payload::NONE).unwrap();
    let q = [0.1; 6];
    estimator
        .observe(&robot, &q, &[0.0; 6], &[0.0; 6], &robot.gravity_wrench(&q))
        .unwrap();
    let before = estimator.clone();
    let nan = Wrench::from([f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(
        estimator.observe(&robot, &q, &[0.0; 6], &[0.0; 6], &nan),
        Err(EstimatorError::NonFinite("wrench"))
    );
    let mut bad_q = q;
    bad_q[3] = f64::INFINITY;
    assert_eq!(
        estimator.observe(
            &robot,
            &bad_q,
            &[0.0; 6],
            &[0.0; 6],
            &robot.gravity_wrench(&q)
        ),
        Err(EstimatorError::NonFinite("joint state"))
    );
    assert_eq!(estimator, before);
    let config = EstimatorConfig {
        force_noise: 0.0,
        ..EstimatorConfig::KR1000
    };
    assert_eq!(
        PayloadEstimator::new(config, &Payload::NONE).err(),
        Some(EstimatorError::Config("force_noise"))
    );
}

#[test]
fn finite_but_implausible_samples_are_refused_and_change_nothing() {
    // One fx = 1e300 gave 1.66e299 kg with a standard deviation of 0.0036; one qd = 1e100
    // made every later estimate unsolvable.
    let robot = KukaKr1000Titan;
    let mut estimator = PayloadEstimator::new(EstimatorConfig::KR1000, &Payload::NONE).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let payload = carried();
    for k in 0..2000 {
        let (q, qd, qdd) = motion(k as f64 * 1e-3);
        let w = noisy(
            &mut rng,
            robot.base_wrench_with_payload(&q, &qd, &qdd, &payload),
        );
        estimator.observe(&robot, &q, &qd, &qdd, &w).unwrap();
    }
    let before = estimator.clone();
    let (q, qd, qdd) = motion(0.5);
    let huge = robot.base_wrench(&q, &qd, &qdd) + Wrench::from([1e300, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let refused = estimator.observe(&robot, &q, &qd, &qdd, &huge).unwrap_err();
    assert_eq!(
        refused.to_string(),
        "payload sample refused: fx = 1e300 is beyond the plausibility limit 1e10"
    );
    let mut fast = qd;
    fast[2] = 1e100;
    let w = robot.base_wrench(&q, &qd, &qdd);
    assert!(matches!(
        estimator.observe(&robot, &q, &fast, &qdd, &w),
        Err(EstimatorError::Implausible(dh_dynamics::Implausible {
            what: "qd",
            index: 2,
            ..
        }))
    ));
    let regressor = robot.payload_regressor(&q, &qd, &qdd) * 1e20;
    assert!(matches!(
        estimator.add_sample(&regressor, &w),
        Err(EstimatorError::Implausible(_))
    ));
    assert_eq!(estimator, before);
    let estimate = estimator.estimate().unwrap();
    assert!(
        (estimate.payload.mass() - 800.0).abs() < 4.0,
        "{}",
        estimate.payload.mass()
    );
}

#[test]
fn no_samples_is_no_estimate() {
    // From the prior alone it gave a mass of 2.2e-320 kg.
    let estimator = PayloadEstimator::new(EstimatorConfig::KR1000, &Payload::NONE).unwrap();
    assert_eq!(estimator.estimate(), Err(EstimatorError::NoSamples));
    assert_eq!(
        EstimatorError::NoSamples.to_string(),
        "payload estimate: no sample taken since the estimator was reset"
    );
}

#[test]
fn a_million_samples_of_one_state_still_give_an_estimate() {
    // The prior drowns in rounding; the estimator still solves, physically possible, and
    // explains the state it saw to 0.2 % of the payload's weight (the constrained solve on
    // such ill-conditioned sums stops at its step bound before the last digits).
    let robot = KukaKr1000Titan;
    let truth = carried();
    let (q, qd, qdd) = motion(0.3);
    let reading = robot.base_wrench_with_payload(&q, &qd, &qdd, &truth);
    let mut estimator = PayloadEstimator::new(EstimatorConfig::KR1000, &Payload::NONE).unwrap();
    for _ in 0..1_000_000 {
        estimator.observe(&robot, &q, &qd, &qdd, &reading).unwrap();
    }
    let estimate = estimator.estimate().unwrap();
    let predicted = robot.base_wrench_with_payload(&q, &qd, &qdd, &estimate.payload);
    let error = predicted - reading;
    let weight = truth.mass() * 9.80665;
    assert!(error.force.norm() < 2e-3 * weight, "{error:?}");
    assert!(error.moment.norm() < 2e-3 * weight * 0.3, "{error:?}");
}
