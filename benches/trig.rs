//! The sines and cosines of a robot's joints: `N` scalar calls of the platform's `sin_cos`
//! (what generated code used before) against the branch-free kernel over all `N` angles at
//! once (`dh_core::trig::sin_cos_array`), for 6 and 7 joints, and the kernel's AVX2 copy (what
//! generated code runs on a CPU with AVX2, `dh_dynamics::dispatch`). `benches/run.sh` reports
//! them.

use criterion::{criterion_group, criterion_main, Criterion};
use dh_dynamics::dispatch::{self, Compiled, Fusion};
use dh_dynamics::trig::sin_cos_array;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn angles<const N: usize>() -> Vec<[f64; N]> {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    (0..64)
        .map(|_| std::array::from_fn(|_| rng.random_range(-3.5..3.5)))
        .collect()
}

/// The kernel as a body of generated code, so that its AVX2 copy can be timed.
struct Kernel<const N: usize>;

impl<const N: usize> Compiled<([f64; N],)> for Kernel<N> {
    type Output = ([f64; N], [f64; N]);
    #[inline(always)]
    fn run<F: Fusion>((x,): ([f64; N],)) -> Self::Output {
        sin_cos_array(x)
    }
}

fn bench<const N: usize>(c: &mut Criterion) {
    let states = angles::<N>();
    let mut group = c.benchmark_group(format!("sin_cos_{N}"));
    let mut k = 0usize;
    group.bench_function("scalar", |b| {
        b.iter(|| {
            k = (k + 1) % states.len();
            let x = black_box(&states[k]);
            let mut out = ([0.0; N], [0.0; N]);
            for (i, angle) in x.iter().enumerate() {
                (out.0[i], out.1[i]) = angle.sin_cos();
            }
            black_box(out)
        })
    });
    group.bench_function("array", |b| {
        b.iter(|| {
            k = (k + 1) % states.len();
            black_box(sin_cos_array(*black_box(&states[k])))
        })
    });
    if dispatch::avx2_copy::<Kernel<N>, _>((states[0],)).is_some() {
        group.bench_function("array_avx2", |b| {
            b.iter(|| {
                k = (k + 1) % states.len();
                black_box(dispatch::avx2_copy::<Kernel<N>, _>((*black_box(
                    &states[k],
                ),)))
            })
        });
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench::<6>(c);
    bench::<7>(c);
}

criterion_group!(trig, benches);
criterion_main!(trig);
