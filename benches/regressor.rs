//! The runtime regressor that identification and excitation design evaluate at every sample
//! (`dh_dynamics::model::base_parameters`): one state per pass of the f64 recursion against
//! 4 and 8 states per pass on `Lanes` (ns per call; report.py divides by the states).

use criterion::{criterion_group, criterion_main, Criterion};
use dh_dynamics::model::base_parameters::{full_regressor, full_regressor_lanes};
use dh_dynamics::model::{Chain, Robot};
use dh_dynamics::Lanes;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn lanes<const L: usize>(values: &[Vec<f64>]) -> Vec<Lanes<L>> {
    (0..values[0].len())
        .map(|j| Lanes(std::array::from_fn(|k| values[k][j])))
        .collect()
}

fn bench(c: &mut Criterion, stem: &str) {
    let path = format!("{}/robots/{stem}.yaml", env!("CARGO_MANIFEST_DIR"));
    let chain = Chain::without_regrouping(&Robot::from_path(path).unwrap());
    let n = chain.steps.len();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut states = |r: f64| -> Vec<Vec<f64>> {
        (0..8)
            .map(|_| (0..n).map(|_| rng.random_range(-r..r)).collect())
            .collect()
    };
    let (q, qd, qdd) = (states(3.0), states(2.0), states(5.0));
    let mut group = c.benchmark_group(format!("regressor_{stem}"));
    group.bench_function("single", |b| {
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) & 7;
            full_regressor(
                &chain,
                black_box(&q[k]),
                black_box(&qd[k]),
                black_box(&qdd[k]),
            )
        })
    });
    let (q4, qd4, qdd4) = (lanes::<4>(&q), lanes::<4>(&qd), lanes::<4>(&qdd));
    group.bench_function("lanes4", |b| {
        b.iter(|| full_regressor_lanes(&chain, black_box(&q4), black_box(&qd4), black_box(&qdd4)))
    });
    let (q8, qd8, qdd8) = (lanes::<8>(&q), lanes::<8>(&qd), lanes::<8>(&qdd));
    group.bench_function("lanes8", |b| {
        b.iter(|| full_regressor_lanes(&chain, black_box(&q8), black_box(&qd8), black_box(&qdd8)))
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench(c, "kuka_kr1000");
    bench(c, "franka_panda");
}

criterion_group!(regressor, benches);
criterion_main!(regressor);
