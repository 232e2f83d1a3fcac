//! Random robot files for property tests: DOF 1-12, both conventions, both joint types, every
//! unit, random sensor poses, gravity, optional base link, and random physically valid inertias
//! with products of inertia.
#![allow(dead_code)]

use nalgebra::{Matrix3, Rotation3, Vector3};
use proptest::prelude::*;

#[derive(Clone, Debug)]
struct Units {
    mm: bool,
    deg: bool,
    kg_mm2: bool,
}

/// A robot file's text, written in the chosen units.
pub fn robot_file() -> impl Strategy<Value = String> {
    let units = (any::<bool>(), any::<bool>(), any::<bool>()).prop_map(|(mm, deg, kg_mm2)| Units {
        mm,
        deg,
        kg_mm2,
    });
    let joint = (
        any::<bool>(), // prismatic
        prop_oneof![
            Just(0.0),
            Just(90.0),
            Just(-90.0),
            Just(180.0),
            -180.0..180.0f64
        ], // alpha, deg
        -1.0..1.0f64,  // a, m
        -1.0..1.0f64,  // d, m
        prop_oneof![Just(0.0), Just(90.0), Just(-90.0), -180.0..180.0f64], // theta, deg
        0.0..50.0f64,  // mass
        prop::array::uniform3(-0.5..0.5f64), // com
        prop::array::uniform3(0.0..1.0f64), // second moments
        prop::array::uniform3(-3.2..3.2f64), // inertia axes (rpy)
    );
    (
        units,
        any::<bool>(),
        prop::collection::vec(joint, 1..=12),
        prop::array::uniform3(-1.0..1.0f64),
        prop::array::uniform3(-3.2..3.2f64),
        prop::array::uniform3(-10.0..10.0f64),
        prop::option::of((1.0..500.0f64, prop::array::uniform3(-0.5..0.5f64))),
    )
        .prop_map(|(units, standard, joints, origin, rpy, gravity, base)| {
            let len = |v: f64| if units.mm { v * 1000.0 } else { v };
            let ang = |v: f64| if units.deg { v } else { v.to_radians() };
            let inertia_unit = if units.kg_mm2 { 1e6 } else { 1.0 };
            let vec = |v: [f64; 3]| format!("[{:?}, {:?}, {:?}]", len(v[0]), len(v[1]), len(v[2]));
            let mut text = format!(
                "name: random_robot\nconvention: {}\nunits: {{length: {}, angle: {}, inertia: {}}}\n\
                 gravity: [{:?}, {:?}, {:?}]\nsensor:\n  origin: {}\n  rpy: [{:?}, {:?}, {:?}]\n",
                if standard { "standard" } else { "modified" },
                if units.mm { "mm" } else { "m" },
                if units.deg { "deg" } else { "rad" },
                if units.kg_mm2 { "kg*mm^2" } else { "kg*m^2" },
                gravity[0], gravity[1], gravity[2],
                vec(origin),
                ang(rpy[0] * 57.29577951308232), ang(rpy[1] * 57.29577951308232), ang(rpy[2] * 57.29577951308232),
            );
            if let Some((mass, com)) = base {
                text += &format!("base:\n  mass: {mass:?}\n  com: {}\n  inertia: {{xx: 1.0, yy: 2.0, zz: 2.5}}\n", vec(com));
            }
            text += "joints:\n";
            for (prismatic, alpha, a, d, theta, mass, com, moments, axes) in joints {
                // I = R diag(y+z, x+z, x+y) R^T is always physically possible.
                let [x, y, z] = moments.map(|v| v * mass * 0.1);
                let r = Rotation3::from_euler_angles(axes[0], axes[1], axes[2]).into_inner();
                let i: Matrix3<f64> = r * Matrix3::from_diagonal(&Vector3::new(y + z, x + z, x + y)) * r.transpose() * inertia_unit;
                text += &format!(
                    "  - type: {}\n    alpha: {:?}\n    a: {:?}\n    d: {:?}\n    theta: {:?}\n    link:\n      mass: {mass:?}\n      com: {}\n      \
                     inertia: {{xx: {:?}, yy: {:?}, zz: {:?}, xy: {:?}, xz: {:?}, yz: {:?}}}\n",
                    if prismatic { "prismatic" } else { "revolute" },
                    ang(alpha), len(a), len(d), ang(theta), vec(com),
                    i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)],
                );
            }
            text
        })
}
