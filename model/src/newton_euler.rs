//! The forward/backward Newton-Euler recursion, written once over [`Scalar`]: with `f64` it is
//! the numeric reference, with `dh-codegen`'s symbolic `Expr` it records the generated code.
//!
//! Formulation (Khalil & Kleinfinger, modified D-H): each link's inertia enters as its mass m,
//! first moment MS = m*c and inertia J about its frame's origin, and angular terms go through
//! U = skew(wd) + skew(w)^2. This needs fewer multiplications than the COM form.
//! Gravity enters as a base acceleration of -g.

use crate::chain::Chain;
use crate::frames::{angle_sin_cos, joint_sin_cos, StepRotation};
use crate::model::JointKind;
use crate::scalar::{c, constant_vector, cross, mat_vec, named, Scalar};
use nalgebra::{Matrix3, Vector3};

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

    /// w x (J w) for a constant symmetric J, as a combination of the products: it costs only
    /// multiplications by constants (three for a diagonal J) instead of fifteen.
    fn gyroscopic(&self, j: &Matrix3<f64>, link: usize) -> Vector3<S> {
        let p = self;
        let (jxx, jyy, jzz, jxy, jxz, jyz) = (
            j[(0, 0)],
            j[(1, 1)],
            j[(2, 2)],
            j[(0, 1)],
            j[(0, 2)],
            j[(1, 2)],
        );
        let term = |k: f64, name: &str, v: &S| parameter::<S>(k, name, link) * v.clone();
        Vector3::new(
            term(jxz, "XZ", &p.xy)
                + term(jyz, "YZ", &(p.yy.clone() - p.zz.clone()))
                + term(jzz - jyy, "ZZ_YY", &p.yz)
                - term(jxy, "XY", &p.xz),
            term(jxy, "XY", &p.yz)
                + term(jxz, "XZ", &(p.zz.clone() - p.xx.clone()))
                + term(jxx - jzz, "XX_ZZ", &p.xz)
                - term(jyz, "YZ", &p.xy),
            term(jyz, "YZ", &p.xz)
                + term(jxy, "XY", &(p.xx.clone() - p.yy.clone()))
                + term(jyy - jxx, "YY_XX", &p.xy)
                - term(jxz, "XZ", &p.yz),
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

/// Runs the recursion for joint positions `q`, velocities `qd` and accelerations `qdd` (SI).
/// All three slices must have `chain.dof()` entries.
pub fn inverse_dynamics<S: Scalar>(chain: &Chain, q: &[S], qd: &[S], qdd: &[S]) -> Dynamics<S> {
    let n = chain.dof();
    assert!(
        q.len() == n && qd.len() == n && qdd.len() == n,
        "joint state of the wrong length"
    );

    // Forward: velocities and accelerations of every joint frame, in that frame.
    let mut rotations = Vec::with_capacity(n);
    let mut offsets = Vec::with_capacity(n);
    let mut forces = Vec::with_capacity(n);
    let mut moments = Vec::with_capacity(n);
    let mut w: Vector3<S> = Vector3::zeros();
    let mut wd: Vector3<S> = Vector3::zeros();
    let mut vd: Vector3<S> = constant_vector(&-chain.gravity);
    let mut u: Matrix3<S> = Matrix3::zeros();
    for (i, step) in chain.steps.iter().enumerate() {
        let link = i + 1;
        let (sin_alpha, cos_alpha) = angle_sin_cos::<S>(step.alpha);
        let (sin_theta, cos_theta, d) = match step.kind {
            JointKind::Revolute => {
                let (s, co) = joint_sin_cos(&q[i], step.theta, link);
                (s, co, c::<S>(step.d))
            }
            JointKind::Prismatic => {
                let (s, co) = angle_sin_cos::<S>(step.theta);
                (
                    s,
                    co,
                    (q[i].clone() + c(step.d)).named(|| format!("d{link}")),
                )
            }
        };
        let rotation = StepRotation {
            sin_alpha,
            cos_alpha,
            sin_theta,
            cos_theta,
        };
        // Origin of this frame in the parent frame.
        let p = rotation.child_origin(step.a, d);
        let w_parent = named(rotation.to_child(&w), || format!("wp{link}"));
        let wd_parent = rotation.to_child(&wd);
        let vd_parent = rotation.to_child(&(vd.clone() + mat_vec(&u, &p)));
        let qd_i = qd[i].clone();
        let qdd_i = qdd[i].clone();
        match step.kind {
            JointKind::Revolute => {
                // w_parent x (qd z) = (w_y qd, -w_x qd, 0)
                w = Vector3::new(
                    w_parent.x.clone(),
                    w_parent.y.clone(),
                    w_parent.z.clone() + qd_i.clone(),
                );
                wd = Vector3::new(
                    wd_parent.x.clone() + w_parent.y.clone() * qd_i.clone(),
                    wd_parent.y.clone() - w_parent.x.clone() * qd_i,
                    wd_parent.z.clone() + qdd_i,
                );
                vd = vd_parent;
            }
            JointKind::Prismatic => {
                let two_qd = c::<S>(2.0) * qd_i;
                w = w_parent.clone();
                wd = wd_parent;
                vd = Vector3::new(
                    vd_parent.x.clone() + w_parent.y.clone() * two_qd.clone(),
                    vd_parent.y.clone() - w_parent.x.clone() * two_qd,
                    vd_parent.z.clone() + qdd_i,
                );
            }
        }
        w = named(w, || format!("w{link}"));
        wd = named(wd, || format!("wd{link}"));
        vd = named(vd, || format!("vd{link}"));
        let products = VelocityProducts::of(&w, link);
        u = products.angular_operator(&wd, link);

        let body = &step.body;
        let (mass, ms, j) = body_parameters::<S>(body, link);
        let force = vd.clone() * mass + mat_vec(&u, &ms);
        let moment =
            mat_vec(&j, &wd) + products.gyroscopic(&body.inertia_at_origin, link) + cross(&ms, &vd);
        forces.push(named(force, || format!("fi{link}")));
        moments.push(named(moment, || format!("ni{link}")));
        rotations.push(rotation);
        offsets.push(p);
    }

    // Backward: force and moment each link receives from its parent, in its own frame.
    let mut joint_torques = vec![S::zero(); n];
    let mut f: Vector3<S> = Vector3::zeros();
    let mut m: Vector3<S> = Vector3::zeros();
    for i in (0..n).rev() {
        let link = i + 1;
        let (f_child, m_child) = match rotations.get(i + 1) {
            Some(r) => {
                let f_child = named(r.to_parent(&f), || format!("fc{link}"));
                let m_child = r.to_parent(&m) + cross(&offsets[i + 1], &f_child);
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
    let f1 = named(rotations[0].to_parent(&f), || "f01".to_owned());
    let mut base_force = f1.clone();
    let mut base_moment = rotations[0].to_parent(&m) + cross(&offsets[0], &f1);
    if let Some(base) = &chain.base {
        let vd0 = constant_vector::<S>(&-chain.gravity);
        let (mass, ms, _) = body_parameters::<S>(base, 0);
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
