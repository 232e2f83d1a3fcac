//! Structure-aware mutations of robot files: each real robot file becomes a tree of mappings,
//! lists and scalars, which mutations change before it is written back as YAML (flow style,
//! with anchors and aliases where a mutation puts them).

use dh_codegen::{generate, record, Function, Source};
use dh_model::{reference, Chain};
use dh_model::{JointKind, Link, Robot};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

/// A YAML document as the mutations see it.
#[derive(Clone, Debug)]
enum Tree {
    Scalar(String),
    Seq(Vec<Tree>),
    Map(Vec<(String, Tree)>),
    Anchored(String, Box<Tree>),
    Alias(String),
}

impl Tree {
    fn write(&self, out: &mut String) {
        match self {
            Tree::Scalar(s) => out.push_str(s),
            Tree::Seq(items) => {
                out.push('[');
                for (i, item) in items.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    item.write(out);
                }
                out.push(']');
            }
            Tree::Map(entries) => {
                out.push('{');
                for (i, (k, v)) in entries.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    out.push_str(k);
                    out.push_str(": ");
                    v.write(out);
                }
                out.push('}');
            }
            Tree::Anchored(name, tree) => {
                out.push('&');
                out.push_str(name);
                out.push(' ');
                tree.write(out);
            }
            Tree::Alias(name) => {
                out.push('*');
                out.push_str(name);
            }
        }
    }

    /// Every node, depth first, as a path of child indices.
    fn paths(&self, at: &mut Vec<usize>, all: &mut Vec<Vec<usize>>) {
        all.push(at.clone());
        let children: Vec<&Tree> = match self {
            Tree::Seq(items) => items.iter().collect(),
            Tree::Map(entries) => entries.iter().map(|(_, v)| v).collect(),
            Tree::Anchored(_, t) => vec![t],
            _ => vec![],
        };
        for (i, child) in children.into_iter().enumerate() {
            at.push(i);
            child.paths(at, all);
            at.pop();
        }
    }

    fn at(&mut self, path: &[usize]) -> &mut Tree {
        match path.split_first() {
            None => self,
            Some((&i, rest)) => match self {
                Tree::Seq(items) => items[i].at(rest),
                Tree::Map(entries) => entries[i].1.at(rest),
                Tree::Anchored(_, t) => t.at(rest),
                _ => self,
            },
        }
    }
}

fn number(v: f64) -> Tree {
    Tree::Scalar(format!("{v:?}"))
}

fn vector(v: &[f64]) -> Tree {
    Tree::Seq(v.iter().map(|&x| number(x)).collect())
}

fn link(l: &Link) -> Tree {
    let i = &l.inertia;
    let mut entries = vec![
        ("mass".to_owned(), number(l.mass)),
        ("com".to_owned(), vector(l.com.as_slice())),
        (
            "inertia".to_owned(),
            Tree::Map(
                [
                    ("xx", i.xx),
                    ("yy", i.yy),
                    ("zz", i.zz),
                    ("xy", i.xy),
                    ("xz", i.xz),
                    ("yz", i.yz),
                ]
                .iter()
                .map(|(k, v)| ((*k).to_owned(), number(*v)))
                .collect(),
            ),
        ),
    ];
    if let Some(c) = &l.capsule {
        entries.push((
            "capsule".to_owned(),
            Tree::Map(vec![
                ("from".to_owned(), vector(c.from.as_slice())),
                ("to".to_owned(), vector(c.to.as_slice())),
                ("radius".to_owned(), number(c.radius)),
            ]),
        ));
    }
    Tree::Map(entries)
}

/// The robot as a tree, in SI units and radians, as `robot_file::to_yaml` would write it.
fn tree_of(robot: &Robot) -> Tree {
    let rad = |a: dh_model::angle::Angle| number(a.radians());
    let mut entries = vec![
        ("name".to_owned(), Tree::Scalar(format!("{:?}", robot.name))),
        (
            "convention".to_owned(),
            Tree::Scalar(robot.convention.as_str().to_owned()),
        ),
        ("gravity".to_owned(), vector(robot.gravity.as_slice())),
        (
            "sensor".to_owned(),
            Tree::Map(vec![
                ("origin".to_owned(), vector(robot.sensor.origin.as_slice())),
                (
                    "rpy".to_owned(),
                    Tree::Seq(robot.sensor.rpy.iter().map(|a| rad(*a)).collect()),
                ),
            ]),
        ),
    ];
    if let Some(base) = &robot.base {
        entries.push(("base".to_owned(), link(base)));
    }
    let joints = robot
        .joints
        .iter()
        .map(|j| {
            Tree::Map(vec![
                ("name".to_owned(), Tree::Scalar(format!("{:?}", j.name))),
                (
                    "type".to_owned(),
                    Tree::Scalar(
                        match j.kind {
                            JointKind::Revolute => "revolute",
                            JointKind::Prismatic => "prismatic",
                        }
                        .to_owned(),
                    ),
                ),
                ("alpha".to_owned(), rad(j.alpha)),
                ("a".to_owned(), number(j.a)),
                ("d".to_owned(), number(j.d)),
                ("theta".to_owned(), rad(j.theta)),
                ("link".to_owned(), link(&j.link)),
            ])
        })
        .collect();
    entries.push(("joints".to_owned(), Tree::Seq(joints)));
    Tree::Map(entries)
}

const HOSTILE: &[&str] = &[
    "1e308",
    "-1e308",
    ".nan",
    ".inf",
    "-.inf",
    "-0.0",
    "1e-320",
    "0",
    "-1",
    "1e12",
    "1e13",
    "\"text\"",
    "null",
    "true",
    "~",
    "[]",
    "{}",
    "\"\\u0000\"",
    "\"é✓\"",
    "0x10",
    "12abc",
    "revolute",
    "standard",
    "!!str 3",
];

/// One to four mutations.
fn mutate(tree: &mut Tree, rng: &mut ChaCha8Rng) -> String {
    let mut prefix = String::new();
    for _ in 0..rng.random_range(1..5) {
        let mut all = Vec::new();
        tree.paths(&mut Vec::new(), &mut all);
        let path = all[rng.random_range(0..all.len())].clone();
        match rng.random_range(0..10) {
            0 | 1 => {
                *tree.at(&path) = Tree::Scalar(HOSTILE[rng.random_range(0..HOSTILE.len())].into())
            }
            2 => {
                // More joints, past the limit sometimes.
                if let Tree::Map(entries) = tree {
                    if let Some((_, Tree::Seq(joints))) =
                        entries.iter_mut().find(|(k, _)| k == "joints")
                    {
                        let most = if rng.random_bool(0.1) { 300 } else { 8 };
                        let copies = rng.random_range(1..most);
                        let pattern = joints[rng.random_range(0..joints.len())].clone();
                        joints.extend(std::iter::repeat_n(pattern, copies));
                    }
                }
            }
            3 => {
                if let Tree::Map(entries) = tree.at(&path) {
                    if !entries.is_empty() {
                        let i = rng.random_range(0..entries.len());
                        if rng.random_bool(0.5) {
                            entries.remove(i);
                        } else {
                            let duplicate = entries[i].clone();
                            entries.push(duplicate);
                        }
                    }
                }
            }
            4 => {
                if let Tree::Map(entries) = tree.at(&path) {
                    entries.push(("extra".to_owned(), Tree::Scalar("1".into())));
                }
            }
            5 => {
                // Deep nesting.
                let depth = rng.random_range(1..80);
                let node = tree.at(&path);
                let mut wrapped = node.clone();
                for _ in 0..depth {
                    wrapped = Tree::Seq(vec![wrapped]);
                }
                *node = wrapped;
            }
            6 => {
                // An alias fan-out: a list of many aliases to an anchored list of many values.
                let width = rng.random_range(2..3000);
                let inner = Tree::Seq(vec![Tree::Scalar("1".into()); width]);
                let mut items = vec![Tree::Anchored("a".into(), Box::new(inner))];
                items.extend(std::iter::repeat_n(Tree::Alias("a".into()), width));
                *tree.at(&path) = Tree::Seq(items);
            }
            7 => {
                // The same node named once and used twice.
                let node = tree.at(&path).clone();
                if !matches!(node, Tree::Anchored(..) | Tree::Alias(_)) {
                    *tree.at(&path) = Tree::Anchored("b".into(), Box::new(node));
                    let mut all = Vec::new();
                    tree.paths(&mut Vec::new(), &mut all);
                    let other = all[rng.random_range(0..all.len())].clone();
                    if !other.starts_with(&path) && !path.starts_with(&other) && other > path {
                        *tree.at(&other) = Tree::Alias("b".into());
                    }
                }
            }
            8 => {
                prefix = ["\u{feff}", "# comment\n", "---\n", "%YAML 1.1\n---\n", ""]
                    [rng.random_range(0..5)]
                .into()
            }
            _ => {
                if let Tree::Scalar(s) = tree.at(&path) {
                    if let Ok(v) = s.parse::<f64>() {
                        *s = format!(
                            "{:?}",
                            v * [-1.0, 1e6, 1e-6, 0.0, 2.0][rng.random_range(0..5)]
                        );
                    }
                }
            }
        }
    }
    let mut text = prefix;
    tree.write(&mut text);
    text.push('\n');
    text
}

pub struct Report {
    pub inputs: usize,
    pub accepted: usize,
    pub refused: usize,
    pub slowest: Duration,
    pub elapsed: Duration,
    pub findings: Vec<String>,
}

/// Whether the recorded graph of an accepted robot computes what the reference does.
fn graph_agrees(robot: &Robot, rng: &mut ChaCha8Rng) -> Result<(), String> {
    let n = robot.dof();
    let state = |rng: &mut ChaCha8Rng, r: f64| -> Vec<f64> {
        (0..n).map(|_| rng.random_range(-r..r)).collect()
    };
    let (q, qd, qdd) = (state(rng, 3.0), state(rng, 2.0), state(rng, 5.0));
    let one_pass =
        Function::named("base_wrench_and_joint_torques").expect("a row of the API table");
    let recorded = record(robot, &Chain::new(robot), one_pass);
    let got = recorded.evaluate(&q, &qd, &qdd);
    let want = reference(&Chain::without_regrouping(robot), &q, &qd, &qdd);
    let expected: Vec<f64> = want
        .force
        .iter()
        .chain(want.moment.iter())
        .chain(want.joint_torques.iter())
        .copied()
        .collect();
    let scale = expected.iter().fold(1e-9f64, |m, v| m.max(v.abs()));
    if !expected.iter().all(|v| v.is_finite()) {
        return Ok(()); // Values at the limits overflow in both: nothing to compare.
    }
    match got
        .iter()
        .zip(&expected)
        .find(|(a, b)| (*a - *b).is_nan() || (*a - *b).abs() > 1e-9 * scale)
    {
        Some((a, b)) => Err(format!(
            "generated graph {a} vs reference {b} (scale {scale})"
        )),
        None => Ok(()),
    }
}

pub fn run(budget: Duration, seed: u64) -> Report {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots");
    let mut originals: Vec<Robot> = std::fs::read_dir(dir)
        .expect("robots/")
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "yaml"))
        .map(|e| Robot::from_path(e.path()).expect("the robot files are valid"))
        .collect();
    originals.sort_by(|a, b| a.name.cmp(&b.name));
    let trees: Vec<Tree> = originals.iter().map(tree_of).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let started = Instant::now();
    let mut report = Report {
        inputs: 0,
        accepted: 0,
        refused: 0,
        slowest: Duration::ZERO,
        elapsed: Duration::ZERO,
        findings: Vec::new(),
    };
    while started.elapsed() < budget {
        let mut tree = trees[report.inputs % trees.len()].clone();
        let text = mutate(&mut tree, &mut rng);
        report.inputs += 1;
        let one = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            match dh_model::parse_robot("fuzz.yaml", &text) {
                Ok(robot) => {
                    let tokens = generate(
                        &robot,
                        &Source {
                            display_path: "fuzz.yaml",
                            origin: "fuzz.yaml",
                            track: &[],
                        },
                        dh_codegen::variants::Variants {
                            f32: true,
                            batch: true,
                        },
                        &quote::quote!(::dh_dynamics),
                    );
                    if tokens.is_empty() {
                        return Err("accepted, but nothing generated".to_owned());
                    }
                    graph_agrees(&robot, &mut rng.clone()).map(|()| true)
                }
                Err(error) if error.problems.is_empty() => {
                    Err("refused without a problem".to_owned())
                }
                Err(_) => Ok(false),
            }
        }));
        let took = one.elapsed();
        report.slowest = report.slowest.max(took);
        match outcome {
            Ok(Ok(true)) => report.accepted += 1,
            Ok(Ok(false)) => report.refused += 1,
            Ok(Err(what)) => report.findings.push(format!("{what}:\n{}", excerpt(&text))),
            Err(_) => report
                .findings
                .push(format!("panicked:\n{}", excerpt(&text))),
        }
        if took > Duration::from_secs(5) {
            report
                .findings
                .push(format!("took {took:?}:\n{}", excerpt(&text)));
        }
    }
    report.elapsed = started.elapsed();
    report
}

fn excerpt(text: &str) -> String {
    if text.len() <= 2000 {
        text.to_owned()
    } else {
        format!(
            "{} ... ({} bytes)",
            &text[..text.char_indices().nth(2000).map_or(text.len(), |(i, _)| i)],
            text.len()
        )
    }
}
