//! URDF robots converted to modified D-H, against Pinocchio and MuJoCo reading the same files
//! with their own parsers (`validation/make_urdf_fixtures.py`): 16 serial arms and chains of
//! `example-robot-data` nobody here wrote, the Panda with its fingers locked.

mod support;

use dh_dynamics::model::urdf::{parse_urdf, JointPosition, UrdfOptions};
use dh_dynamics::model::{reference, Chain};
use support::Fixture;

/// At most this far from each engine, relative to the quantity's largest magnitude over the
/// fixture (issue 13 asks 1e-9).
const TOLERANCE: f64 = 1e-9;

struct Entry {
    stem: String,
    urdf: String,
    tip: String,
    locked: Vec<String>,
    dof: usize,
    engines: Vec<String>,
    total_mass: f64,
}

fn index() -> Vec<Entry> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/validation/fixtures/urdf/index.json"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let strings = |v: &serde_json::Value| -> Vec<String> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().to_owned())
            .collect()
    };
    json.as_object()
        .unwrap()
        .iter()
        .map(|(stem, e)| Entry {
            stem: stem.clone(),
            urdf: e["urdf"].as_str().unwrap().to_owned(),
            tip: e["tip"].as_str().unwrap().to_owned(),
            locked: strings(&e["locked"]),
            dof: e["dof"].as_u64().unwrap() as usize,
            engines: strings(&e["engines"]),
            total_mass: e["total_mass"].as_f64().unwrap(),
        })
        .collect()
}

fn convert(entry: &Entry) -> dh_dynamics::model::urdf::Conversion {
    let path = format!("{}/{}", env!("CARGO_MANIFEST_DIR"), entry.urdf);
    let text = std::fs::read_to_string(&path).unwrap();
    let options = UrdfOptions {
        tip: Some(entry.tip.clone()),
        locked: entry
            .locked
            .iter()
            .map(|j| (j.clone(), JointPosition::ZERO))
            .collect(),
        ..UrdfOptions::default()
    };
    match parse_urdf(&entry.urdf, &text, &options) {
        Ok(conversion) => conversion,
        // `2dof_planar` makes no type name: a robot file referring to the URDF names it.
        Err(e) if e.to_string().contains("makes no Rust identifier") => {
            let named = UrdfOptions {
                name: Some(entry.stem.clone()),
                ..options
            };
            parse_urdf(&entry.urdf, &text, &named).unwrap_or_else(|e| panic!("{e}"))
        }
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn every_urdf_matches_both_engines() {
    let entries = index();
    assert_eq!(entries.len(), 18);
    let mut report = Vec::new();
    for entry in &entries {
        let conversion = convert(entry);
        let robot = &conversion.robot;
        assert_eq!(robot.dof(), entry.dof, "{}", entry.stem);
        assert!(
            (robot.total_mass() - entry.total_mass).abs() <= 1e-12 * entry.total_mass,
            "{}: mass {} vs {}",
            entry.stem,
            robot.total_mass(),
            entry.total_mass
        );
        let chain = Chain::new(robot);
        let fixture = Fixture::load(&format!("urdf/{}", entry.stem));
        let n = entry.dof;
        let names = |prefix: &str, count: usize| -> Vec<String> {
            (1..=count).map(|i| format!("{prefix}{i}")).collect()
        };
        let wrench = ["fx", "fy", "fz", "tx", "ty", "tz"];
        let gravity = ["gfx", "gfy", "gfz", "gtx", "gty", "gtz"];
        let mut worst = 0.0f64;
        for engine in &entry.engines {
            let mut ours = Vec::new();
            let mut theirs = Vec::new();
            for row in &fixture.rows {
                let q = fixture.columns(row, names("q", n));
                let qd = fixture.columns(row, names("qd", n));
                let qdd = fixture.columns(row, names("qdd", n));
                let moving = reference(&chain, &q, &qd, &qdd);
                let resting = reference(&chain, &q, &vec![0.0; n], &vec![0.0; n]);
                let mut mine: Vec<f64> = moving
                    .force
                    .iter()
                    .chain(moving.moment.iter())
                    .copied()
                    .collect();
                mine.extend(resting.force.iter().chain(resting.moment.iter()));
                mine.extend(&moving.joint_torques);
                let mut columns: Vec<String> =
                    wrench.iter().map(|w| format!("{engine}_{w}")).collect();
                columns.extend(gravity.iter().map(|w| format!("{engine}_{w}")));
                columns.extend(names(&format!("{engine}_tau"), n));
                ours.push(mine);
                theirs.push(fixture.columns(row, columns));
            }
            // Relative to each quantity's largest magnitude over the states: the force, the
            // moment (moving and at rest) and the joint torques (each joint's own).
            let groups: Vec<std::ops::Range<usize>> = [0..3, 3..6, 6..9, 9..12]
                .into_iter()
                .chain((12..12 + n).map(|k| k..k + 1))
                .collect();
            for k in 0..ours[0].len() {
                let group = groups.iter().find(|g| g.contains(&k)).unwrap().clone();
                let scale = theirs
                    .iter()
                    .flat_map(|r| r[group.clone()].iter())
                    .fold(1e-12f64, |m, v| m.max(v.abs()));
                for (a, b) in ours.iter().zip(&theirs) {
                    let error = (a[k] - b[k]).abs() / scale;
                    worst = worst.max(error);
                    assert!(
                        error <= TOLERANCE,
                        "{} {engine} column {k}: {} vs {} ({error:e} of scale)",
                        entry.stem,
                        a[k],
                        b[k]
                    );
                }
            }
        }
        report.push(format!("{}: {worst:.1e}", entry.stem));
    }
    println!(
        "largest difference of scale per URDF: {}",
        report.join(", ")
    );
}
