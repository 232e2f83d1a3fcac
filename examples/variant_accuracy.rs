//! Accuracy figures for BENCHMARKS.md (`benches/run.sh`), one JSON line each:
//! - `trig`: the largest distance, in ulp, of `dh_dynamics::trig::sin_cos_array` from libm's
//!   sine and cosine over a million angles spread over |x| <= 1e4 rad;
//! - per robot: the f32 one pass against the f64 one pass on 10 000 random states, the
//!   largest error of each quantity (force, moment, joint torques) relative to that quantity's
//!   largest magnitude over the states.

use dh_dynamics::trig::{sin_cos_array, ulp_distance as ulps};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml", f32);
dh_dynamics::dh_robot!("robots/franka_panda.yaml", f32);
dh_dynamics::dh_robot!("robots/stanford_arm.yaml", f32);

macro_rules! f32_error {
    ($robot:ident, $n:literal, $stem:literal) => {{
        use dh_dynamics::RobotDynamics;
        let mut rng = ChaCha8Rng::seed_from_u64(32);
        let (mut scale, mut error) = ([0.0f64; 3], [0.0f64; 3]);
        for _ in 0..10_000 {
            let mut state =
                |r: f64| -> [f64; $n] { std::array::from_fn(|_| rng.random_range(-r..r)) };
            let (q, qd, qdd) = (state(3.2), state(2.0), state(5.0));
            let (wrench, tau) = $robot.base_wrench_and_joint_torques(&q, &qd, &qdd);
            let narrow = |v: [f64; $n]| v.map(|x| x as f32);
            let (w32, tau32) =
                $robot::base_wrench_and_joint_torques_f32(&narrow(q), &narrow(qd), &narrow(qdd));
            let pairs: [(Vec<f64>, Vec<f32>); 3] = [
                (wrench.force.as_slice().to_vec(), w32[..3].to_vec()),
                (wrench.moment.as_slice().to_vec(), w32[3..].to_vec()),
                (tau.to_vec(), tau32.to_vec()),
            ];
            for (g, (exact, single)) in pairs.iter().enumerate() {
                for (e, s) in exact.iter().zip(single) {
                    scale[g] = scale[g].max(e.abs());
                    error[g] = error[g].max((e - f64::from(*s)).abs());
                }
            }
        }
        let r: Vec<f64> = (0..3).map(|g| error[g] / scale[g]).collect();
        println!(
            "{{\"robot\": \"{}\", \"force\": {:e}, \"moment\": {:e}, \"torques\": {:e}}}",
            $stem, r[0], r[1], r[2]
        );
    }};
}

fn main() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut worst = 0;
    for _ in 0..125_000 {
        let x: [f64; 8] = std::array::from_fn(|_| rng.random_range(-1.0e4..1.0e4));
        let (s, c) = sin_cos_array(x);
        for k in 0..8 {
            let (ls, lc) = libm::sincos(x[k]);
            worst = worst.max(ulps(s[k], ls)).max(ulps(c[k], lc));
        }
    }
    println!("{{\"trig\": {{\"angles\": 1000000, \"range\": 1e4, \"max_ulp\": {worst}}}}}");
    f32_error!(KukaKr1000Titan, 6, "kuka_kr1000");
    f32_error!(FrankaPanda, 7, "franka_panda");
    f32_error!(StanfordArm, 6, "stanford_arm");
}
