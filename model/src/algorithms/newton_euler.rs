//! The forward/backward Newton-Euler recursion, written once over [`Scalar`]: with `f64` it is
//! the numeric reference, with `dh-codegen`'s symbolic `Expr` it records the generated code.
//!
//! Formulation (Khalil & Kleinfinger, modified D-H): each link's inertia enters as its mass m,
//! first moment MS = m*c and inertia J about its frame's origin, and angular terms go through
//! U = skew(wd) + skew(w)^2. This needs fewer multiplications than the COM form.
//! Gravity enters as a base acceleration of -g. The regressors (the wrench per unit of each
//! inertial parameter, from the same forward pass) are in `regressors`.

use crate::chain::{moved_parameters, split_invariant, step_placement, Chain, Parameters};
use crate::frames::StepRotation;
use crate::joint_space::Carried;
use crate::robot::JointKind;
use crate::scalar::{c, constant_vector, cross, mat_vec, named, Scalar};
use dh_core::inertia::PARAMETERS;
use nalgebra::{Matrix3, Vector3};

mod regressors;
pub use regressors::{
    joint_torque_regressors, link_regressors, payload_regressor, payload_torque_regressor,
};

/// What one pass of the recursion yields.
#[derive(Clone, Debug, PartialEq)]
pub struct Dynamics<S> {
    /// Force the robot exerts on the sensor, in {S}, N.
    pub force: Vector3<S>,
    /// Moment the robot exerts on the sensor about the origin of {S}, in {S}, N*m.
    pub moment: Vector3<S>,
    /// Joint torques (N*m) or forces (N).
    pub joint_torques: Vec<S>,
}

/// The six products w_i w_j of an angular velocity, shared by U and the gyroscopic term.
struct VelocityProducts<S> {
    xx: S,
    yy: S,
    zz: S,
    xy: S,
    xz: S,
    yz: S,
}

impl<S: Scalar> VelocityProducts<S> {
    fn of(w: &Vector3<S>, link: usize) -> Self {
        let (x, y, z) = (&w.x, &w.y, &w.z);
        let n = |s: S, what: &str| s.named(|| format!("{what}{link}"));
        VelocityProducts {
            xx: n(x.clone() * x.clone(), "wxx"),
            yy: n(y.clone() * y.clone(), "wyy"),
            zz: n(z.clone() * z.clone(), "wzz"),
            xy: n(x.clone() * y.clone(), "wxy"),
            xz: n(x.clone() * z.clone(), "wxz"),
            yz: n(y.clone() * z.clone(), "wyz"),
        }
    }

    /// U = skew(wd) + skew(w) skew(w), so that U p = wd x p + w x (w x p).
    fn angular_operator(&self, wd: &Vector3<S>, link: usize) -> Matrix3<S> {
        let p = self;
        let m = Matrix3::new(
            -(p.yy.clone() + p.zz.clone()),
            p.xy.clone() - wd.z.clone(),
            p.xz.clone() + wd.y.clone(),
            p.xy.clone() + wd.z.clone(),
            -(p.xx.clone() + p.zz.clone()),
            p.yz.clone() - wd.x.clone(),
            p.xz.clone() - wd.y.clone(),
            p.yz.clone() + wd.x.clone(),
            -(p.xx.clone() + p.yy.clone()),
        );
        Matrix3::from_fn(|r, k| {
            m[(r, k)]
                .clone()
                .named(|| format!("u{link}_{}{}", r + 1, k + 1))
        })
    }

    /// J wd + w x (J w) for a symmetric J, grouped by J's entries so that each costs the
    /// fewest products: a diagonal entry enters J wd once and w x (J w) only through the
    /// differences ZZ - YY, XX - ZZ, YY - XX (one product each for two entries); an
    /// off-diagonal entry e multiplies its own vector e wd + w x (e w), three products instead
    /// of five. `extra` is an inertia known only at run time (a payload's) added to the
    /// constant J of the link.
    fn inertial_moment(
        &self,
        j: &Matrix3<f64>,
        extra: Option<&Matrix3<S>>,
        wd: &Vector3<S>,
        link: usize,
    ) -> Vector3<S> {
        let p = self;
        // The run-time part of each coefficient: an entry of `extra` or a difference of two.
        let e = |r: usize, k: usize| extra.map(|x| x[(r, k)].clone());
        let d = |a: usize, b: usize| extra.map(|x| x[(a, a)].clone() - x[(b, b)].clone());
        let term = |k: f64, name: &str, more: Option<S>, v: S| {
            let coefficient = parameter::<S>(k, name, link);
            let coefficient = match more {
                Some(more) => coefficient + more,
                None => coefficient,
            };
            coefficient * v
        };
        let (xx, yy, zz, xy, xz, yz) = (&p.xx, &p.yy, &p.zz, &p.xy, &p.xz, &p.yz);
        let (wx, wy, wz) = (wd.x.clone(), wd.y.clone(), wd.z.clone());
        // Off-diagonal entries: e wd + w x (e w) for e = E_ab + E_ba.
        let jxy = j[(0, 1)];
        let jxz = j[(0, 2)];
        let jyz = j[(1, 2)];
        Vector3::new(
            term(j[(0, 0)], "XX", e(0, 0), wx.clone())
                + term(j[(2, 2)] - j[(1, 1)], "ZZ_YY", d(2, 1), yz.clone())
                + term(jxy, "XY", e(0, 1), wy.clone() - xz.clone())
                + term(jxz, "XZ", e(0, 2), wz.clone() + xy.clone())
                + term(jyz, "YZ", e(1, 2), yy.clone() - zz.clone()),
            term(j[(1, 1)], "YY", e(1, 1), wy.clone())
                + term(j[(0, 0)] - j[(2, 2)], "XX_ZZ", d(0, 2), xz.clone())
                + term(jxy, "XY", e(0, 1), wx.clone() + yz.clone())
                + term(jxz, "XZ", e(0, 2), zz.clone() - xx.clone())
                + term(jyz, "YZ", e(1, 2), wz.clone() - xy.clone()),
            term(j[(2, 2)], "ZZ", e(2, 2), wz)
                + term(j[(1, 1)] - j[(0, 0)], "YY_XX", d(1, 0), xy.clone())
                + term(jxy, "XY", e(0, 1), xx.clone() - yy.clone())
                + term(jxz, "XZ", e(0, 2), wx - yz.clone())
                + term(jyz, "YZ", e(1, 2), wy + xz.clone()),
        )
    }
}

/// An inertial parameter of link `link` (0 for the base), named as in Khalil's notation:
/// `M`, `MX`..`MZ` (first moment), `XX`..`ZZ` (inertia about the frame's origin), and
/// differences such as `ZZ_YY` (ZZ - YY).
fn parameter<S: Scalar>(value: f64, name: &str, link: usize) -> S {
    // The name is only built for the symbolic scalar: numbers never call the closure.
    S::parameter(value, || format!("{name}{link}"))
}

/// Mass, first moment and inertia of a body as named parameters.
fn body_parameters<S: Scalar>(
    body: &crate::chain::BodyInertia,
    link: usize,
) -> (S, Vector3<S>, Matrix3<S>) {
    let h = &body.first_moment;
    let j = &body.inertia_at_origin;
    let p = |v: f64, name: &str| parameter::<S>(v, name, link);
    const NAMES: [[&str; 3]; 3] = [["XX", "XY", "XZ"], ["YX", "YY", "YZ"], ["ZX", "ZY", "ZZ"]];
    (
        p(body.mass, "M"),
        Vector3::new(p(h.x, "MX"), p(h.y, "MY"), p(h.z, "MZ")),
        Matrix3::from_fn(|r, k| {
            // The tensor is symmetric up to rounding in regrouping: an entry below the
            // diagonal that differs from its mirror by an ulp keeps a name of its own (`YX`).
            let (a, b) = if r > k && j[(r, k)].to_bits() == j[(k, r)].to_bits() {
                (k, r)
            } else {
                (r, k)
            };
            p(j[(r, k)], NAMES[a][b])
        }),
    )
}

/// The motion of one joint frame {i}, in {i}, and the step into it from its parent.
struct FrameMotion<S> {
    /// Parent frame -> this frame.
    rotation: StepRotation<S>,
    /// Origin of this frame in the parent frame.
    offset: Vector3<S>,
    w: Vector3<S>,
    wd: Vector3<S>,
    /// Acceleration of the origin, gravity included (the base accelerates at -g).
    vd: Vector3<S>,
    products: VelocityProducts<S>,
    /// skew(wd) + skew(w)^2.
    u: Matrix3<S>,
}

/// The forward pass: every joint frame's motion, from the base out, handed to `visit` as it is
/// made (so that each link's terms follow its kinematics in the recorded code).
fn forward_pass<S: Scalar>(
    chain: &Chain,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    mut visit: impl FnMut(usize, &FrameMotion<S>),
) -> Vec<FrameMotion<S>> {
    let n = chain.dof();
    assert!(
        q.len() == n && qd.len() == n && qdd.len() == n,
        "joint state of the wrong length"
    );
    let mut frames: Vec<FrameMotion<S>> = Vec::with_capacity(n);
    for (i, step) in chain.steps.iter().enumerate() {
        let link = i + 1;
        let (w, wd, vd, u) = match frames.last() {
            Some(f) => (f.w.clone(), f.wd.clone(), f.vd.clone(), f.u.clone()),
            None => (
                Vector3::zeros(),
                Vector3::zeros(),
                constant_vector(&-chain.gravity),
                Matrix3::zeros(),
            ),
        };
        let (rotation, p) = step.frame(&q[i], link);
        let w_parent = named(rotation.to_child(&w), || format!("wp{link}"));
        let wd_parent = rotation.to_child(&wd);
        let vd_parent = rotation.to_child(&(vd + mat_vec(&u, &p)));
        let qd_i = qd[i].clone();
        let qdd_i = qdd[i].clone();
        let (w, wd, vd) = match step.kind {
            JointKind::Revolute => (
                // w_parent x (qd z) = (w_y qd, -w_x qd, 0)
                Vector3::new(
                    w_parent.x.clone(),
                    w_parent.y.clone(),
                    w_parent.z.clone() + qd_i.clone(),
                ),
                Vector3::new(
                    wd_parent.x.clone() + w_parent.y.clone() * qd_i.clone(),
                    wd_parent.y.clone() - w_parent.x.clone() * qd_i,
                    wd_parent.z.clone() + qdd_i,
                ),
                vd_parent,
            ),
            JointKind::Prismatic => {
                let two_qd = c::<S>(2.0) * qd_i;
                (
                    w_parent.clone(),
                    wd_parent,
                    Vector3::new(
                        vd_parent.x.clone() + w_parent.y.clone() * two_qd.clone(),
                        vd_parent.y.clone() - w_parent.x.clone() * two_qd,
                        vd_parent.z.clone() + qdd_i,
                    ),
                )
            }
        };
        let w = named(w, || format!("w{link}"));
        let wd = named(wd, || format!("wd{link}"));
        let vd = named(vd, || format!("vd{link}"));
        let products = VelocityProducts::of(&w, link);
        let u = products.angular_operator(&wd, link);
        let frame = FrameMotion {
            rotation,
            offset: p,
            w,
            wd,
            vd,
            products,
            u,
        };
        visit(i, &frame);
        frames.push(frame);
    }
    frames
}

/// The classical acceleration of `point`, fixed to the last link and given in the chain's last
/// joint frame, then the last link's angular acceleration, both in that frame: the forward pass
/// without gravity (the base at rest), `vd + wd x p + w x (w x p)` at the point.
pub fn last_link_acceleration<S: Scalar>(
    chain: &Chain,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    point: &Vector3<f64>,
) -> (Vector3<S>, Vector3<S>) {
    let weightless = Chain {
        gravity: Vector3::zeros(),
        ..chain.clone()
    };
    let frames = forward_pass(&weightless, q, qd, qdd, |_, _| {});
    match frames.last() {
        Some(last) => (
            last.vd.clone() + mat_vec(&last.u, &constant_vector(point)),
            last.wd.clone(),
        ),
        // A robot has at least one joint; without any, nothing moves.
        None => (Vector3::zeros(), Vector3::zeros()),
    }
}

/// A payload's ten parameters (the layout of `dh_core::inertia::inertial_parameters`, about
/// the file's frame {N}) as mass, first moment and inertia in the chain's last joint frame.
fn payload_in_last_frame<S: Scalar>(chain: &Chain, p: &[S; PARAMETERS]) -> Parameters<S> {
    let e = |k: usize| p[k].clone();
    let h = Vector3::new(e(1), e(2), e(3));
    let j = Matrix3::new(e(4), e(5), e(6), e(5), e(7), e(8), e(6), e(8), e(9));
    let (rotation, offset) = &chain.flange;
    moved_parameters(&e(0), &h, &j, rotation, &constant_vector(offset))
}

/// Where a payload's parameters enter the recursion: per link (`links[i]` for joint frame
/// i + 1) and for the base. The payload is fixed to the last link; regrouped like the file's
/// links over the last `depth` revolute joints (what each joint's rotation does not see moves
/// to the link before it), so that it joins terms the recursion computes anyway. Any depth
/// gives the same result; the generator picks the cheapest.
struct PayloadShares<S> {
    links: Vec<Option<Parameters<S>>>,
    base: Option<Parameters<S>>,
}

fn add_parameters<S: Scalar>(to: &mut Option<Parameters<S>>, more: Parameters<S>) {
    *to = Some(match to.take() {
        Some((m, h, j)) => (m + more.0, h + more.1, j + more.2),
        None => more,
    });
}

fn payload_shares<S: Scalar>(
    chain: &Chain,
    payload: &[S; PARAMETERS],
    depth: usize,
) -> PayloadShares<S> {
    let n = chain.dof();
    let mut links: Vec<Option<Parameters<S>>> = (0..n).map(|_| None).collect();
    let mut base = None;
    links[n - 1] = Some(payload_in_last_frame(chain, payload));
    for j in (0..n).rev().take(depth) {
        let step = &chain.steps[j];
        let Some(share) = links[j].take() else { break };
        if step.kind != JointKind::Revolute {
            links[j] = Some(share);
            break;
        }
        let (kept, moved) = split_invariant(&share);
        links[j] = Some(kept);
        let (rotation, offset) = step_placement(step);
        let offset = constant_vector(&offset);
        let moved = moved_parameters(&moved.0, &moved.1, &moved.2, &rotation, &offset);
        match j {
            0 => add_parameters(&mut base, moved),
            _ => add_parameters(&mut links[j - 1], moved),
        }
    }
    PayloadShares { links, base }
}

/// Every link's mass, first moment and inertia about its joint frame's origin as named
/// parameters, with a payload's share (regrouped over the last `depth` joints) added: the
/// bodies the recursion moves, for the mass matrix's composite bodies. The base's share of a
/// payload is left out: nothing joint-space sees it.
pub(crate) fn link_parameters<S: Scalar>(
    chain: &Chain,
    payload: Option<Carried<S>>,
) -> Vec<Parameters<S>> {
    let shares = payload.map(|c| payload_shares(chain, c.parameters, c.depth));
    (0..chain.dof())
        .map(|i| link_with_share(chain, i, shares.as_ref().and_then(|s| s.links[i].as_ref())))
        .collect()
}

/// Link `i + 1`'s named parameters plus `share`, a payload's part that it carries.
fn link_with_share<S: Scalar>(
    chain: &Chain,
    i: usize,
    share: Option<&Parameters<S>>,
) -> Parameters<S> {
    let (mut mass, mut ms, mut j) = body_parameters::<S>(&chain.steps[i].body, i + 1);
    if let Some((pm, ph, pj)) = share {
        mass += pm.clone();
        ms += ph.clone();
        j += pj.clone();
    }
    (mass, ms, j)
}

/// Runs the recursion for joint positions `q`, velocities `qd` and accelerations `qdd` (SI).
/// All three slices must have `chain.dof()` entries.
pub fn inverse_dynamics<S: Scalar>(chain: &Chain, q: &[S], qd: &[S], qdd: &[S]) -> Dynamics<S> {
    recursion(chain, q, qd, qdd, None)
}

/// [`inverse_dynamics`] with a payload fixed to the last link: its ten parameters about {N}
/// (`dh_core::Payload::parameters`), which may be run-time inputs of generated code.
/// `regroup_depth` (any value gives the same result, to rounding) is how many joints down
/// from the flange the payload is regrouped: generated code picks the cheapest.
pub fn inverse_dynamics_with_payload<S: Scalar>(
    chain: &Chain,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    payload: &[S; PARAMETERS],
    regroup_depth: usize,
) -> Dynamics<S> {
    let shares = payload_shares(chain, payload, regroup_depth);
    recursion(chain, q, qd, qdd, Some(&shares))
}

fn recursion<S: Scalar>(
    chain: &Chain,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    payload: Option<&PayloadShares<S>>,
) -> Dynamics<S> {
    let n = chain.dof();
    // Forward: each link's inertial force and moment from its frame's motion.
    let mut forces = Vec::with_capacity(n);
    let mut moments = Vec::with_capacity(n);
    let frames = forward_pass(chain, q, qd, qdd, |i, frame| {
        let link = i + 1;
        let body = &chain.steps[i].body;
        let extra = payload.and_then(|p| p.links[i].as_ref());
        let (mass, ms, _) = link_with_share(chain, i, extra);
        let (vd, wd) = (&frame.vd, &frame.wd);
        let force = vd.clone() * mass + mat_vec(&frame.u, &ms);
        let rotational = frame.products.inertial_moment(
            &body.inertia_at_origin,
            extra.map(|(_, _, pj)| pj),
            wd,
            link,
        );
        let moment = rotational + cross(&ms, vd);
        forces.push(named(force, || format!("fi{link}")));
        moments.push(named(moment, || format!("ni{link}")));
    });

    // Backward: force and moment each link receives from its parent, in its own frame.
    let mut joint_torques = vec![S::zero(); n];
    let mut f: Vector3<S> = Vector3::zeros();
    let mut m: Vector3<S> = Vector3::zeros();
    for i in (0..n).rev() {
        let link = i + 1;
        let (f_child, m_child) = match frames.get(i + 1) {
            Some(child) => {
                let f_child = named(child.rotation.to_parent(&f), || format!("fc{link}"));
                let m_child = child.rotation.to_parent(&m) + cross(&child.offset, &f_child);
                (f_child, m_child)
            }
            None => (Vector3::zeros(), Vector3::zeros()),
        };
        f = named(forces[i].clone() + f_child, || format!("f{link}"));
        m = named(moments[i].clone() + m_child, || format!("n{link}"));
        joint_torques[i] = match chain.steps[i].kind {
            JointKind::Revolute => m.z.clone(),
            JointKind::Prismatic => f.z.clone(),
        };
    }

    // The base link and the first joint's link, in {0}.
    let first = &frames[0];
    let f1 = named(first.rotation.to_parent(&f), || "f01".to_owned());
    let mut base_force = f1.clone();
    let mut base_moment = first.rotation.to_parent(&m) + cross(&first.offset, &f1);
    let base_extra = payload.and_then(|p| p.base.as_ref());
    if chain.base.is_some() || base_extra.is_some() {
        let vd0 = constant_vector::<S>(&-chain.gravity);
        let (mut mass, mut ms, _) = match &chain.base {
            Some(base) => body_parameters::<S>(base, 0),
            None => (S::zero(), Vector3::zeros(), Matrix3::zeros()),
        };
        if let Some((pm, ph, _)) = base_extra {
            mass += pm.clone();
            ms += ph.clone();
        }
        base_force += vd0.clone() * mass;
        base_moment += cross(&ms, &vd0);
    }
    // What the robot exerts on the sensor is the opposite of what holds it up; then move the
    // moment to the origin of {S} and express both in {S}.
    let (force, moment) = chain.sensor.wrench(&-base_force, &-base_moment);
    Dynamics {
        force,
        moment,
        joint_torques,
    }
}

/// The f64 reference: base wrench (force, moment in {S}) and joint torques.
pub fn reference(chain: &Chain, q: &[f64], qd: &[f64], qdd: &[f64]) -> Dynamics<f64> {
    inverse_dynamics(chain, q, qd, qdd)
}

/// The f64 reference with a payload's ten parameters about {N}.
pub fn reference_with_payload(
    chain: &Chain,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    payload: &[f64; PARAMETERS],
) -> Dynamics<f64> {
    inverse_dynamics_with_payload(chain, q, qd, qdd, payload, 0)
}
