//! The collision monitor's and the joint monitor's cost per control cycle, and one contact fit,
//! on the KUKA: what a 1 kHz loop (1 ms per cycle) spends on them.

use criterion::{criterion_group, criterion_main, Criterion};
use dh_dynamics::{
    fit_contact, fit_contact_with_joints, CollisionMonitor, JointFriction, JointImpulse,
    JointMonitor, JointMonitorConfig, MonitorConfig, Wrench,
};
use std::hint::black_box;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");
use KukaKr1000Titan as Kuka;

fn monitor(c: &mut Criterion) {
    let q = [0.3, -0.4, 0.6, 0.2, 0.5, -0.3];
    let (qd, qdd) = (
        [0.5, -0.3, 0.2, 0.8, -0.6, 1.0],
        [1.0, 0.5, -1.5, 2.0, 0.3, -0.7],
    );
    let config = MonitorConfig {
        combined_threshold: 0.85,
        ..MonitorConfig::default()
    };
    let mut m = CollisionMonitor::new(Kuka, config).unwrap();
    let rest = Kuka::gravity_wrench(&q);
    m.tare([(&rest, &q)]).unwrap();
    let raw = Kuka::base_wrench(&q, &qd, &qdd);
    let mut t = 0.0;
    let mut group = c.benchmark_group("collision");
    group.bench_function("monitor_update", |b| {
        b.iter(|| {
            t += 1e-3;
            black_box(
                m.update(t, black_box(&raw), black_box(&q), &qd, &qdd)
                    .unwrap(),
            )
        })
    });
    // The momentum observer: mass matrix, bias torques and friction per sample.
    let friction = JointFriction::new([40.0; 6], [60.0; 6], 0.01).unwrap();
    let mut joint = JointMonitor::new(Kuka, JointMonitorConfig::default(), friction).unwrap();
    let tau = Kuka::joint_torques(&q, &qd, &qdd);
    let mut tj = 0.0;
    group.bench_function("joint_monitor_update", |b| {
        b.iter(|| {
            tj += 1e-3;
            black_box(
                joint
                    .update(tj, black_box(&q), black_box(&qd), black_box(&tau))
                    .unwrap(),
            )
        })
    });
    // A 100 N push on the forearm's capsule, seen as an impulse over 0.1 s.
    let capsules = Kuka::capsules(&q);
    let forearm = capsules[3].unwrap();
    let point = nalgebra::Vector3::from(forearm.to) * 0.7
        + nalgebra::Vector3::from(forearm.from) * 0.3
        + nalgebra::Vector3::new(0.0, 0.0, forearm.radius);
    let force = nalgebra::Vector3::new(0.0, 0.0, -10.0);
    let impulse = Wrench::new(force, point.cross(&force));
    group.bench_function("fit_contact", |b| {
        b.iter(|| black_box(fit_contact(black_box(&impulse), &capsules, 0.0)))
    });
    // The same push with the joints' impulse (J^T of it), weighed as in the case study.
    let axes = Kuka::joint_axes(&q);
    let joints = JointImpulse {
        axes,
        impulse: axes.map(|a| a.lever(&point).dot(&force)),
        weight: [0.02, 0.2, 0.25, 0.3, 2.3, 150.0],
    };
    group.bench_function("fit_contact_with_joints", |b| {
        b.iter(|| {
            black_box(fit_contact_with_joints(
                black_box(&impulse),
                &joints,
                &capsules,
                &[true; 6],
                0.0,
            ))
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = monitor
}
criterion_main!(benches);
