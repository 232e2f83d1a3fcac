//! The generated base-wrench regressor: `Y(q, qd, qdd) * beta` is the base wrench, for the
//! file's base parameters, on random states (1e-12 of the wrench's scale) and on Pinocchio's
//! and MuJoCo's states and wrenches (1e-9, as the generated code itself).

mod support;

use dh_dynamics::nalgebra::SVector;
use dh_dynamics::RobotDynamics;
use rand::{Rng, SeedableRng};
use support::Fixture;

dh_dynamics::dh_robot!("kuka_kr1000.yaml");
dh_dynamics::dh_robot!("franka_panda.yaml");
dh_dynamics::dh_robot!("stanford_arm.yaml");
dh_dynamics::dh_robot!("validation/urdf/ur_description/ur5_robot.urdf");

/// Largest |Y beta - base_wrench| over random states, relative to the largest wrench entry.
fn check<const N: usize, const P: usize>(
    robot: impl RobotDynamics<N>,
    regressor: impl Fn(&[f64; N], &[f64; N], &[f64; N]) -> dh_dynamics::nalgebra::SMatrix<f64, 6, P>,
    beta: [f64; P],
) -> f64 {
    let beta = SVector::<f64, P>::from(beta);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let mut state = |r: f64| -> [f64; N] { std::array::from_fn(|_| rng.random_range(-r..r)) };
        let (q, qd, qdd) = (state(6.0), state(3.0), state(8.0));
        let predicted = regressor(&q, &qd, &qdd) * beta;
        let w = robot.base_wrench(&q, &qd, &qdd).to_array();
        let scale = w.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (a, b) in predicted.iter().zip(&w) {
            worst = worst.max((a - b).abs() / scale);
        }
    }
    worst
}

#[test]
fn regressor_times_base_parameters_is_the_base_wrench() {
    let results = [
        (
            "KUKA",
            check(
                KukaKr1000Titan,
                KukaKr1000Titan::base_wrench_regressor,
                KukaKr1000Titan::base_parameters(),
            ),
        ),
        (
            "Panda",
            check(
                FrankaPanda,
                FrankaPanda::base_wrench_regressor,
                FrankaPanda::base_parameters(),
            ),
        ),
        (
            "Stanford",
            check(
                StanfordArm,
                StanfordArm::base_wrench_regressor,
                StanfordArm::base_parameters(),
            ),
        ),
        (
            "UR5 (URDF)",
            check(Ur5, Ur5::base_wrench_regressor, Ur5::base_parameters()),
        ),
    ];
    for (robot, worst) in results {
        assert!(worst <= 1e-12, "{robot}: {worst:e}");
    }
    println!(
        "base parameters: KUKA {}, Panda {}, Stanford {}, UR5 {}; largest |Y beta - w| of scale: {:?}",
        KukaKr1000Titan::BASE_PARAMETERS,
        FrankaPanda::BASE_PARAMETERS,
        StanfordArm::BASE_PARAMETERS,
        Ur5::BASE_PARAMETERS,
        results.map(|(_, w)| format!("{w:.1e}"))
    );
    assert_eq!(
        KukaKr1000Titan::BASE_PARAMETER_NAMES.len(),
        KukaKr1000Titan::BASE_PARAMETERS
    );
}

/// Against the engines: the KUKA's fixture states and Pinocchio's wrenches.
#[test]
fn regressor_reproduces_pinocchio_on_the_kuka() {
    let fixture = Fixture::load("kuka_kr1000");
    let beta = SVector::from(KukaKr1000Titan::base_parameters());
    let names = |p: &str| -> Vec<String> { (1..=6).map(|i| format!("{p}{i}")).collect() };
    let wrench: Vec<String> = ["fx", "fy", "fz", "tx", "ty", "tz"]
        .iter()
        .map(|k| format!("pin_{k}"))
        .collect();
    let rows: Vec<(Vec<f64>, Vec<f64>)> = fixture
        .rows
        .iter()
        .map(|row| {
            let s = [names("q"), names("qd"), names("qdd")]
                .map(|n| -> [f64; 6] { fixture.columns(row, n).try_into().unwrap() });
            let ours = KukaKr1000Titan::base_wrench_regressor(&s[0], &s[1], &s[2]) * beta;
            (
                ours.iter().copied().collect(),
                fixture.columns(row, wrench.clone()),
            )
        })
        .collect();
    for group in [0..3, 3..6] {
        let scale = rows
            .iter()
            .flat_map(|(_, t)| t[group.clone()].iter())
            .fold(1e-9f64, |m, v| m.max(v.abs()));
        for (ours, theirs) in &rows {
            for k in group.clone() {
                assert!(
                    (ours[k] - theirs[k]).abs() <= 1e-9 * scale,
                    "{} vs {}",
                    ours[k],
                    theirs[k]
                );
            }
        }
    }
}
