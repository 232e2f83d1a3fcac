//! What carrying a payload costs on the KUKA: the generated functions with and without one,
//! the payload regressor, and the estimator's per-sample update and its solve (unconstrained,
//! and when the physical-possibility constraint acts).

use criterion::{criterion_group, criterion_main, Criterion};
use dh_dynamics::{EstimatorConfig, Payload, PayloadEstimator};
use std::hint::black_box;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");
use KukaKr1000Titan as Kuka;

fn payload(c: &mut Criterion) {
    let q = [0.3, -0.4, 0.6, 0.2, 0.5, -0.3];
    let (qd, qdd) = (
        [0.5, -0.3, 0.2, 0.8, -0.6, 1.0],
        [1.0, 0.5, -1.5, 2.0, 0.3, -0.7],
    );
    let carried = Payload::new(
        800.0,
        [0.12, -0.18, 0.3],
        [95.0, 80.0, 60.0, 6.0, -4.0, 3.0],
    )
    .expect("a possible payload");
    let mut group = c.benchmark_group("payload");
    group.bench_function("base_wrench_and_joint_torques", |b| {
        b.iter(|| Kuka::base_wrench_and_joint_torques(black_box(&q), &qd, &qdd))
    });
    group.bench_function("base_wrench_and_joint_torques_with_payload", |b| {
        b.iter(|| {
            Kuka::base_wrench_and_joint_torques_with_payload(black_box(&q), &qd, &qdd, &carried)
        })
    });
    group.bench_function("payload_regressor", |b| {
        b.iter(|| Kuka::payload_regressor(black_box(&q), &qd, &qdd))
    });
    let reading = Kuka::base_wrench_with_payload(&q, &qd, &qdd, &carried);
    let mut estimator = PayloadEstimator::new(EstimatorConfig::KR1000, &Payload::NONE)
        .expect("a valid configuration");
    // What `estimate` solves after a grasp: 2 s of a motion at 1 kHz.
    let mut window = estimator.clone();
    for k in 0..2000 {
        let s = k as f64 * 1e-3;
        let w = |i: usize| 1.0 + i as f64;
        let q: [f64; 6] = std::array::from_fn(|i| q[i] + 0.5 * (s * w(i)).sin());
        let qd: [f64; 6] = std::array::from_fn(|i| 0.5 * w(i) * (s * w(i)).cos());
        let qdd: [f64; 6] = std::array::from_fn(|i| -0.5 * w(i) * w(i) * (s * w(i)).sin());
        let reading = Kuka::base_wrench_with_payload(&q, &qd, &qdd, &carried);
        window
            .observe(&Kuka, &q, &qd, &qdd, &reading)
            .expect("finite");
    }
    group.bench_function("estimator_observe", |b| {
        b.iter(|| {
            estimator
                .observe(&Kuka, black_box(&q), &qd, &qdd, black_box(&reading))
                .expect("finite")
        })
    });
    group.bench_function("estimate", |b| {
        b.iter(|| black_box(&window).estimate().expect("an estimate"))
    });
    // Nothing carried, a few static samples: least squares is impossible, the constraint acts.
    let mut empty = PayloadEstimator::new(EstimatorConfig::KR1000, &Payload::NONE)
        .expect("a valid configuration");
    let rest = Kuka::gravity_wrench(&q) - dh_dynamics::Wrench::from([0.0, 0.0, 3.0, 0.0, 0.0, 0.0]);
    for _ in 0..10 {
        empty
            .observe(&Kuka, &q, &[0.0; 6], &[0.0; 6], &rest)
            .expect("finite");
    }
    assert!(empty.estimate().expect("an estimate").constrained);
    group.bench_function("estimate_constrained", |b| {
        b.iter(|| black_box(&empty).estimate().expect("an estimate"))
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = payload
}
criterion_main!(benches);
