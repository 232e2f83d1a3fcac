//! ns per call of the generated functions and of the f64 reference recursion (the runtime
//! algorithm over the model), side by side for every robot, and for random chains of growing
//! DOF. `benches/run.sh` turns criterion's estimates into BENCHMARKS.md.

use criterion::{criterion_group, Criterion};
use dh_dynamics::model::{reference, Chain, Robot};
use dh_dynamics::{Lanes, RobotDynamics};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml", f32, batch);
dh_dynamics::dh_robot!("robots/franka_panda.yaml", f32, batch);
dh_dynamics::dh_robot!("robots/stanford_arm.yaml", f32, batch);
dh_dynamics::dh_robot!("benches/robots/chain_2.yaml", f32, batch);
dh_dynamics::dh_robot!("benches/robots/chain_6.yaml", f32, batch);
dh_dynamics::dh_robot!("benches/robots/chain_12.yaml", f32, batch);
dh_dynamics::dh_robot!("benches/robots/chain_24.yaml");
dh_dynamics::dh_robot!("benches/robots/chain_48.yaml");

/// A batch of random states, cycled so the compiler cannot specialise on one.
struct States<const N: usize> {
    q: Vec<[f64; N]>,
    qd: Vec<[f64; N]>,
    qdd: Vec<[f64; N]>,
}

/// `L` states per value, the states taken in order.
type Batches<const L: usize, const N: usize> = Vec<[Lanes<L>; N]>;

impl<const N: usize> States<N> {
    /// q, qd and qdd as batches of `L` states.
    fn lanes<const L: usize>(&self) -> (Batches<L, N>, Batches<L, N>, Batches<L, N>) {
        let batches = |v: &[[f64; N]]| -> Batches<L, N> {
            v.chunks_exact(L)
                .map(|chunk| Lanes::gather(&<[[f64; N]; L]>::try_from(chunk).unwrap()))
                .collect()
        };
        (batches(&self.q), batches(&self.qd), batches(&self.qdd))
    }

    fn new() -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        let mut make = |r: f64| -> Vec<[f64; N]> {
            (0..64)
                .map(|_| std::array::from_fn(|_| rng.random_range(-r..r)))
                .collect()
        };
        States {
            q: make(3.0),
            qd: make(2.0),
            qdd: make(5.0),
        }
    }
}

fn load_chain(file: &str) -> Chain {
    let path = format!("{}/{file}", env!("CARGO_MANIFEST_DIR"));
    Chain::new(&Robot::from_path(path).unwrap())
}

fn bench_robot<R: RobotDynamics<N> + Default, const N: usize>(
    c: &mut Criterion,
    label: &str,
    file: &str,
    all: bool,
) {
    let states = States::<N>::new();
    let robot = R::default();
    let chain = load_chain(file);
    let zeros = [0.0; N];
    let mut group = c.benchmark_group(label);
    let mut k = 0usize;
    let mut next = || {
        k = (k + 1) & 63;
        k
    };
    group.bench_function("base_wrench_and_joint_torques/generated", |b| {
        b.iter(|| {
            let i = next();
            robot.base_wrench_and_joint_torques(
                black_box(&states.q[i]),
                black_box(&states.qd[i]),
                black_box(&states.qdd[i]),
            )
        })
    });
    group.bench_function("base_wrench_and_joint_torques/reference", |b| {
        b.iter(|| {
            let i = next();
            reference(
                &chain,
                black_box(&states.q[i]),
                black_box(&states.qd[i]),
                black_box(&states.qdd[i]),
            )
        })
    });
    if all {
        group.bench_function("base_wrench/generated", |b| {
            b.iter(|| {
                let i = next();
                robot.base_wrench(
                    black_box(&states.q[i]),
                    black_box(&states.qd[i]),
                    black_box(&states.qdd[i]),
                )
            })
        });
        group.bench_function("joint_torques/generated", |b| {
            b.iter(|| {
                let i = next();
                robot.joint_torques(
                    black_box(&states.q[i]),
                    black_box(&states.qd[i]),
                    black_box(&states.qdd[i]),
                )
            })
        });
        group.bench_function("gravity_wrench/generated", |b| {
            b.iter(|| {
                let i = next();
                robot.gravity_wrench(black_box(&states.q[i]))
            })
        });
        // The reference has one algorithm: each function is a full pass.
        group.bench_function("gravity_wrench/reference", |b| {
            b.iter(|| {
                let i = next();
                reference(&chain, black_box(&states.q[i]), &zeros, &zeros)
            })
        });
        // Joint-space dynamics, against Pinocchio's crba and aba (benches/pinocchio).
        group.bench_function("mass_matrix/generated", |b| {
            b.iter(|| {
                let i = next();
                robot.mass_matrix(black_box(&states.q[i]))
            })
        });
        let torques: Vec<[f64; N]> = (0..64)
            .map(|i| robot.joint_torques(&states.q[i], &states.qd[i], &states.qdd[i]))
            .collect();
        group.bench_function("forward_dynamics/generated", |b| {
            b.iter(|| {
                let i = next();
                robot.forward_dynamics(
                    black_box(&states.q[i]),
                    black_box(&states.qd[i]),
                    black_box(&torques[i]),
                )
            })
        });
    }
    group.finish();
}

/// The one pass in f32 and on batches of 4 and 8 states (`dh_robot!(path, f32, batch)`), in
/// the robot's group: `base_wrench_and_joint_torques/f32`, `/batch4`, `/batch8` (ns per call;
/// report.py divides a batch's time by its states).
macro_rules! bench_variants {
    ($c:expr, $label:expr, $robot:ident, $n:literal) => {{
        let states = States::<$n>::new();
        let to_f32 = |v: &Vec<[f64; $n]>| -> Vec<[f32; $n]> {
            v.iter().map(|s| s.map(|x| x as f32)).collect()
        };
        let (q32, qd32, qdd32) = (to_f32(&states.q), to_f32(&states.qd), to_f32(&states.qdd));
        let (q4, qd4, qdd4) = states.lanes::<4>();
        let (q8, qd8, qdd8) = states.lanes::<8>();
        let mut group = $c.benchmark_group($label);
        let mut k = 0usize;
        group.bench_function("base_wrench_and_joint_torques/f32", |b| {
            b.iter(|| {
                k = (k + 1) & 63;
                $robot::base_wrench_and_joint_torques_f32(
                    black_box(&q32[k]),
                    black_box(&qd32[k]),
                    black_box(&qdd32[k]),
                )
            })
        });
        group.bench_function("base_wrench_and_joint_torques/batch4", |b| {
            b.iter(|| {
                k = (k + 1) & 15;
                $robot::base_wrench_and_joint_torques_batch(
                    black_box(&q4[k]),
                    black_box(&qd4[k]),
                    black_box(&qdd4[k]),
                )
            })
        });
        group.bench_function("base_wrench_and_joint_torques/batch8", |b| {
            b.iter(|| {
                k = (k + 1) & 7;
                $robot::base_wrench_and_joint_torques_batch(
                    black_box(&q8[k]),
                    black_box(&qd8[k]),
                    black_box(&qdd8[k]),
                )
            })
        });
        group.finish();
    }};
}

fn robots(c: &mut Criterion) {
    bench_robot::<KukaKr1000Titan, 6>(c, "kuka_kr1000", "robots/kuka_kr1000.yaml", true);
    bench_variants!(c, "kuka_kr1000", KukaKr1000Titan, 6);
    bench_robot::<FrankaPanda, 7>(c, "franka_panda", "robots/franka_panda.yaml", true);
    bench_variants!(c, "franka_panda", FrankaPanda, 7);
    bench_robot::<StanfordArm, 6>(c, "stanford_arm", "robots/stanford_arm.yaml", true);
    bench_variants!(c, "stanford_arm", StanfordArm, 6);
}

fn chains(c: &mut Criterion) {
    bench_robot::<Chain2, 2>(c, "chain_2", "benches/robots/chain_2.yaml", false);
    bench_variants!(c, "chain_2", Chain2, 2);
    bench_robot::<Chain6, 6>(c, "chain_6", "benches/robots/chain_6.yaml", false);
    bench_variants!(c, "chain_6", Chain6, 6);
    bench_robot::<Chain12, 12>(c, "chain_12", "benches/robots/chain_12.yaml", false);
    bench_variants!(c, "chain_12", Chain12, 12);
    bench_robot::<Chain24, 24>(c, "chain_24", "benches/robots/chain_24.yaml", false);
    bench_robot::<Chain48, 48>(c, "chain_48", "benches/robots/chain_48.yaml", false);
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = robots, chains
}

/// Best of 7 runs of `calls` calls of `call` over the states `0..state_count` (a power of two),
/// ns per call: the loop of `examples/time_one_pass.rs`.
fn best_of_seven<T>(calls: usize, state_count: usize, mut call: impl FnMut(usize) -> T) -> f64 {
    assert!(state_count.is_power_of_two());
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let start = std::time::Instant::now();
        for i in 0..calls {
            black_box(call(i & (state_count - 1)));
        }
        best = best.min(start.elapsed().as_nanos() as f64 / calls as f64);
    }
    best
}

/// q, qd and qdd of the states timed, each value one state or a batch's lanes.
type Motions<'a, E, const N: usize> = (&'a [[E; N]], &'a [[E; N]], &'a [[E; N]]);

/// ns per state of `call` over a million states (best of 7 runs): `q`, `qd` and `qdd` hold
/// `lanes` states per value, the one pass's states one each.
fn ns_per_state<E, const N: usize, T>(
    lanes: usize,
    (q, qd, qdd): Motions<E, N>,
    call: impl Fn(&[E; N], &[E; N], &[E; N]) -> T,
) -> f64 {
    best_of_seven(1_000_000 / lanes, q.len(), |k| {
        call(black_box(&q[k]), black_box(&qd[k]), black_box(&qdd[k]))
    }) / lanes as f64
}

/// The one pass and its batches of 4 and 8 timed one after the other, three rounds, the best of
/// each kept: ns per state. Criterion measures them minutes apart, over which this machine's
/// speed drifts by tens of percent; the throughput goal compares timings taken seconds apart.
macro_rules! adjacent_throughput {
    ($robot:ident, $n:literal) => {{
        let states = States::<$n>::new();
        let (q4, qd4, qdd4) = states.lanes::<4>();
        let (q8, qd8, qdd8) = states.lanes::<8>();
        let mut best = [f64::INFINITY; 3];
        for _ in 0..3 {
            let one = ns_per_state(1, (&states.q, &states.qd, &states.qdd), |q, qd, qdd| {
                $robot.base_wrench_and_joint_torques(q, qd, qdd)
            });
            let four = ns_per_state(
                4,
                (&q4, &qd4, &qdd4),
                $robot::base_wrench_and_joint_torques_batch::<4>,
            );
            let eight = ns_per_state(
                8,
                (&q8, &qd8, &qdd8),
                $robot::base_wrench_and_joint_torques_batch::<8>,
            );
            for (b, t) in best.iter_mut().zip([one, four, eight]) {
                *b = b.min(t);
            }
        }
        best
    }};
}

/// `DH_BENCH_THROUGHPUT=path`: after criterion, the adjacent throughput of every robot with
/// batches, a line `stem one_pass_ns batch4_ns_per_state batch8_ns_per_state` each.
fn throughput(path: &std::ffi::OsStr) {
    let rows = [
        ("kuka_kr1000", adjacent_throughput!(KukaKr1000Titan, 6)),
        ("franka_panda", adjacent_throughput!(FrankaPanda, 7)),
        ("stanford_arm", adjacent_throughput!(StanfordArm, 6)),
        ("chain_2", adjacent_throughput!(Chain2, 2)),
        ("chain_6", adjacent_throughput!(Chain6, 6)),
        ("chain_12", adjacent_throughput!(Chain12, 12)),
    ];
    let text: String = rows
        .iter()
        .map(|(stem, [one, four, eight])| format!("{stem} {one:.2} {four:.2} {eight:.2}\n"))
        .collect();
    std::fs::write(path, text).expect("DH_BENCH_THROUGHPUT names a writable file");
}

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    if let Some(path) = std::env::var_os("DH_BENCH_THROUGHPUT") {
        throughput(&path);
    }
}
