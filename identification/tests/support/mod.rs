//! What the identification tests share: the bundled robots, a link put off its file by the
//! issue's errors, drives of a real Panda's size, and a quick excitation design. (Each test
//! file uses some of it.)
#![allow(dead_code)]

use dh_identification::excitation::{design, Excitation, ExcitationConfig};
use dh_model::{Drive, Friction, Link, Robot};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub fn robot(file: &str) -> Robot {
    Robot::from_path(format!("{}/../robots/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// A massive link off its file by mass +-5 %, centre of mass +-20 mm and each principal
/// moment of a diagonal tensor +-20 % (redrawn until possible); a massless one stays as it is
/// and draws nothing.
pub fn perturb_link(link: &mut Link, rng: &mut ChaCha8Rng) {
    if link.mass == 0.0 {
        return;
    }
    link.mass *= 1.0 + rng.random_range(-0.05..0.05);
    for k in 0..3 {
        link.com[k] += rng.random_range(-0.02..0.02);
    }
    let original = link.inertia;
    loop {
        let mut inertia = original;
        for v in [&mut inertia.xx, &mut inertia.yy, &mut inertia.zz] {
            *v *= 1.0 + rng.random_range(-0.2..0.2);
        }
        let (a, b, c) = (inertia.xx, inertia.yy, inertia.zz);
        if a + b >= c && b + c >= a && a + c >= b {
            link.inertia = inertia;
            return;
        }
    }
}

/// A few candidates' excitation for `robot`: enough for a test.
pub fn excitation(robot: &Robot, seed: u64) -> Excitation {
    let config = ExcitationConfig {
        candidates: 8,
        states: 60,
        seed,
        ..ExcitationConfig::default()
    };
    design(robot, &config, |_| {}).unwrap().excitation
}

/// The file's robot off by masses +-5 %, centres of mass +-20 mm and principal moments +-20 %
/// (kept possible), with drives: Coulomb 0.3 to 1.3 N*m, viscous 0.03 to 0.2 N*m*s/rad,
/// offsets +-0.05 N*m, armature 0.1 to 0.3 kg*m^2, and `smoothing` rad/s.
pub fn perturbed_with_drives(robot: &Robot, seed: u64, smoothing: f64) -> Robot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut truth = robot.clone();
    for joint in &mut truth.joints {
        perturb_link(&mut joint.link, &mut rng);
        joint.drive = Drive {
            armature: rng.random_range(0.1..0.3),
            friction: Friction {
                viscous: rng.random_range(0.03..0.2),
                coulomb: rng.random_range(0.3..1.3),
                offset: rng.random_range(-0.05..0.05),
                smoothing,
            },
        };
    }
    truth
}
