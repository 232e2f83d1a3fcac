//! The bodies an identification works on: each as its ten parameters about the recursion's
//! frame, the prior's spread of each, and the identified parameters back as the robot file's
//! links (in their own frames, massless links kept so).

use super::{Prior, PER_LINK};
use dh_core::inertia::from_inertial_parameters;
use dh_core::pseudo_inertia::Vector;
use dh_model::chain::{link_to_step_frame, BodyInertia, Chain};
use dh_model::{Inertia, Link, Robot};
use nalgebra::{DVector, Matrix3, Vector3};

fn body(p: &[f64]) -> BodyInertia {
    let mut ten = [0.0; PER_LINK];
    ten.copy_from_slice(&p[..PER_LINK]);
    let (mass, first_moment, inertia_at_origin) = from_inertial_parameters(&ten);
    BodyInertia {
        mass,
        first_moment,
        inertia_at_origin,
    }
}

/// The link, in its own frame, of a body whose parameters about the recursion's frame are
/// `p` (`frame`: the link frame's rotation and origin there; identity for the base link).
fn link_of(
    p: &[f64],
    frame: (Matrix3<f64>, Vector3<f64>),
    capsule: Option<dh_model::Capsule>,
) -> Result<Link, String> {
    let b = body(p);
    let (c, about_com) = b
        .about_com()
        .ok_or_else(|| format!("identified mass {} kg is not positive", b.mass))?;
    let (rotation, offset) = frame;
    let com = rotation.transpose() * (c - offset);
    let inertia = rotation.transpose() * about_com * rotation;
    Ok(Link {
        mass: b.mass,
        com,
        inertia: Inertia::from_matrix(&inertia),
        capsule,
    })
}

/// The prior's standard deviation for each of a body's ten parameters.
pub(super) fn prior_scales(b: &BodyInertia, prior: &Prior) -> [f64; PER_LINK] {
    let m = b.mass.max(1e-9);
    let largest = b.inertia_at_origin.symmetric_eigenvalues().max().max(1e-12);
    let mut scales = [prior.inertia_fraction * largest; PER_LINK];
    scales[0] = prior.mass_fraction * m;
    for scale in &mut scales[1..4] {
        *scale = prior.com_offset * m;
    }
    scales
}

/// Every body of the chain, the base link (zero where there is none) first.
pub(super) fn bodies(chain: &Chain) -> Vec<BodyInertia> {
    std::iter::once(chain.base.clone().unwrap_or_else(BodyInertia::zero))
        .chain(chain.steps.iter().map(|s| s.body.clone()))
        .collect()
}

/// The barrier keeps each body within a hair (1e-10 of its size) of the cone: onto it.
pub(super) fn onto_possible(nominal: &[Vector], free: &[bool], delta: &mut DVector<f64>) {
    for (b, body) in nominal.iter().enumerate() {
        if free[b] {
            let p = body + delta.fixed_rows::<PER_LINK>(PER_LINK * b);
            if !dh_core::pseudo_inertia::physically_possible(&p) {
                let onto = dh_core::pseudo_inertia::project(&p) - body;
                delta
                    .fixed_rows_mut::<PER_LINK>(PER_LINK * b)
                    .copy_from(&onto);
            }
        }
    }
}

/// The robot with each identified body back in its link frame, and the joints whose link
/// stays massless.
pub(super) fn identified_robot(
    robot: &Robot,
    solution: &[f64],
    fixed: &[bool],
) -> Result<(Robot, Vec<String>), String> {
    let mut identified = robot.clone();
    let mut massless = Vec::new();
    if !fixed[0] {
        let base = link_of(solution, (Matrix3::identity(), Vector3::zeros()), None)
            .map_err(|e| format!("base link: {e}"))?;
        identified.base = Some(base);
    }
    for i in 0..fixed.len() - 1 {
        if fixed[i + 1] {
            massless.push(robot.joints[i].name.clone());
            continue;
        }
        let p = &solution[PER_LINK * (i + 1)..PER_LINK * (i + 2)];
        identified.joints[i].link = link_of(
            p,
            link_to_step_frame(robot, i),
            robot.joints[i].link.capsule,
        )
        .map_err(|e| format!("{}: {e}", robot.joints[i].name))?;
    }
    Ok((identified, massless))
}
