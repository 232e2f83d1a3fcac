//! The forward/backward Newton-Euler recursion, written once over [`Scalar`]: with `f64` it is
//! the numeric reference, with [`crate::symbolic::Expr`] it records the generated code.
//!
//! Formulation (Khalil & Kleinfinger, modified D-H): each link's inertia enters as its mass m,
//! first moment MS = m*c and inertia J about its frame's origin, and angular terms go through
//! U = skew(wd) + skew(w)^2. This needs fewer multiplications than the COM form.
//! Gravity enters as a base acceleration of -g.

use crate::angle::Angle;
use crate::model::{Convention, JointKind, Link, Robot};
use crate::scalar::Scalar;
use nalgebra::{Matrix3, Vector3};

/// Inertia of a body about the origin of the frame it is expressed in.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyInertia {
    pub mass: f64,
    /// m * c, kg*m.
    pub first_moment: Vector3<f64>,
    /// J = I_c + m (|c|^2 E - c c^T), kg*m^2.
    pub inertia_at_origin: Matrix3<f64>,
}

impl BodyInertia {
    /// From COM, inertia about the COM, and the rigid transform `rotation`, `offset` that maps
    /// coordinates of the link's frame into the frame the recursion uses.
    fn of_link(link: &Link, rotation: &Matrix3<f64>, offset: &Vector3<f64>) -> BodyInertia {
        let c = offset + rotation * link.com;
        let i_c = rotation * link.inertia.matrix() * rotation.transpose();
        let m = link.mass;
        let parallel_axis = (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * m;
        BodyInertia {
            mass: m,
            first_moment: c * m,
            inertia_at_origin: i_c + parallel_axis,
        }
    }
}

/// One joint of the chain in modified form: `RotX(alpha) TransX(a) RotZ(theta) TransZ(d)` from
/// the previous joint frame, with the joint moving about (or along) the new z axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    pub kind: JointKind,
    pub alpha: Angle,
    pub a: f64,
    pub d: f64,
    pub theta: Angle,
    pub body: BodyInertia,
}

/// A robot prepared for the recursion: both conventions become modified steps between joint
/// frames (for standard D-H, the frame just after joint i's motion, before TransX(a_i)
/// RotX(alpha_i); link i's inertia is carried into it).
#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    pub steps: Vec<Step>,
    pub base: Option<BodyInertia>,
    pub gravity: Vector3<f64>,
    /// {S} -> {0}.
    pub sensor_rotation: Matrix3<f64>,
    /// Origin of {S} in {0}.
    pub sensor_origin: Vector3<f64>,
}

fn rot_x(angle: Angle) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

impl BodyInertia {
    fn zero() -> BodyInertia {
        BodyInertia {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            inertia_at_origin: Matrix3::zeros(),
        }
    }

    /// Adds `other`, given in a frame whose origin is at `offset` and whose axes are
    /// `rotation` in this body's frame (the parameters are linear, so bodies just add).
    fn absorb(&mut self, other: &BodyInertia, rotation: &Matrix3<f64>, offset: &Vector3<f64>) {
        let m = other.mass;
        let h = rotation * other.first_moment;
        let p = offset;
        let identity = Matrix3::identity();
        self.inertia_at_origin += rotation * other.inertia_at_origin * rotation.transpose()
            + (identity * p.dot(p) - p * p.transpose()) * m
            + identity * (2.0 * p.dot(&h))
            - p * h.transpose()
            - h * p.transpose();
        self.first_moment += p * m + h;
        self.mass += m;
    }
}

/// Regroups inertial parameters (as in Khalil and Bennis' base parameters) without changing
/// any output: the part of a revolute link's parameters that is invariant under rotation about
/// its joint axis (mass m, first moment MZ along z, inertia diag(J_yy, J_yy, 0)) moves exactly
/// as if it were fixed to the previous link, and exerts no moment about its own axis, so it
/// is moved there, from the flange to the base. Every joint torque and the base wrench are
/// unchanged; the link keeps only what its own rotation sees, and its terms in m*vd vanish.
fn regroup(steps: &mut [Step], base: &mut BodyInertia) {
    for j in (0..steps.len()).rev() {
        if steps[j].kind != JointKind::Revolute {
            continue;
        }
        let body = &mut steps[j].body;
        let a = body.inertia_at_origin[(1, 1)];
        let moved = BodyInertia {
            mass: body.mass,
            first_moment: Vector3::new(0.0, 0.0, body.first_moment.z),
            inertia_at_origin: Matrix3::from_diagonal(&Vector3::new(a, a, 0.0)),
        };
        body.mass = 0.0;
        body.first_moment.z = 0.0;
        body.inertia_at_origin[(0, 0)] -= a;
        body.inertia_at_origin[(1, 1)] = 0.0;
        // Frame j in frame j-1 at q_j = 0; the moved part is symmetric about z_j, so the
        // joint angle does not matter.
        let step = &steps[j];
        let rotation = rot_x(step.alpha) * rot_z(step.theta);
        let offset = rot_x(step.alpha) * Vector3::new(step.a, 0.0, 0.0)
            + rotation * Vector3::new(0.0, 0.0, step.d);
        match j {
            0 => base.absorb(&moved, &rotation, &offset),
            _ => steps[j - 1].body.absorb(&moved, &rotation, &offset),
        }
    }
}

fn rot_z(angle: Angle) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

impl Chain {
    /// The chain the generated code is made from: inertial parameters regrouped.
    pub fn new(robot: &Robot) -> Chain {
        let mut chain = Chain::without_regrouping(robot);
        let base = chain.base.get_or_insert_with(BodyInertia::zero);
        regroup(&mut chain.steps, base);
        chain
    }

    /// Each link with its own inertial parameters, as in the file (for comparisons).
    pub fn without_regrouping(robot: &Robot) -> Chain {
        let joints = &robot.joints;
        let steps = joints
            .iter()
            .enumerate()
            .map(|(i, joint)| match robot.convention {
                Convention::Modified => Step {
                    kind: joint.kind,
                    alpha: joint.alpha,
                    a: joint.a,
                    d: joint.d,
                    theta: joint.theta,
                    body: BodyInertia::of_link(
                        &joint.link,
                        &Matrix3::identity(),
                        &Vector3::zeros(),
                    ),
                },
                Convention::Standard => {
                    let (alpha, a) = match i {
                        0 => (Angle::ZERO, 0.0),
                        _ => (joints[i - 1].alpha, joints[i - 1].a),
                    };
                    // {i} = {i'} TransX(a_i) RotX(alpha_i): the two commute.
                    let offset = Vector3::new(joint.a, 0.0, 0.0);
                    Step {
                        kind: joint.kind,
                        alpha,
                        a,
                        d: joint.d,
                        theta: joint.theta,
                        body: BodyInertia::of_link(&joint.link, &rot_x(joint.alpha), &offset),
                    }
                }
            })
            .collect::<Vec<_>>();
        Chain {
            steps,
            base: robot
                .base
                .as_ref()
                .map(|b| BodyInertia::of_link(b, &Matrix3::identity(), &Vector3::zeros())),
            gravity: robot.gravity,
            sensor_rotation: robot.sensor.rotation(),
            sensor_origin: robot.sensor.origin,
        }
    }

    pub fn dof(&self) -> usize {
        self.steps.len()
    }
}

/// What one pass of the recursion yields.
#[derive(Clone, Debug, PartialEq)]
pub struct Dynamics<S> {
    /// Force the robot exerts on the sensor, in {S}, N.
    pub force: Vector3<S>,
    /// Moment the robot exerts on the sensor about the origin of {S}, in {S}, N*m.
    pub torque: Vector3<S>,
    /// Joint torques (N*m) or forces (N).
    pub joint_torques: Vec<S>,
}

pub(crate) fn c<S: Scalar>(value: f64) -> S {
    S::constant(value)
}

pub(crate) fn constant_vector<S: Scalar>(v: &Vector3<f64>) -> Vector3<S> {
    Vector3::new(c(v.x), c(v.y), c(v.z))
}

pub(crate) fn constant_matrix<S: Scalar>(m: &Matrix3<f64>) -> Matrix3<S> {
    Matrix3::from_fn(|r, k| c(m[(r, k)]))
}

fn named<S: Scalar>(v: Vector3<S>, name: &str) -> Vector3<S> {
    let [x, y, z] = [v.x.clone(), v.y.clone(), v.z.clone()];
    Vector3::new(
        x.named(|| format!("{name}_x")),
        y.named(|| format!("{name}_y")),
        z.named(|| format!("{name}_z")),
    )
}

fn cross<S: Scalar>(a: &Vector3<S>, b: &Vector3<S>) -> Vector3<S> {
    Vector3::new(
        a.y.clone() * b.z.clone() - a.z.clone() * b.y.clone(),
        a.z.clone() * b.x.clone() - a.x.clone() * b.z.clone(),
        a.x.clone() * b.y.clone() - a.y.clone() * b.x.clone(),
    )
}

pub(crate) fn mat_vec<S: Scalar>(m: &Matrix3<S>, v: &Vector3<S>) -> Vector3<S> {
    Vector3::from_fn(|r, _| {
        m[(r, 0)].clone() * v.x.clone()
            + m[(r, 1)].clone() * v.y.clone()
            + m[(r, 2)].clone() * v.z.clone()
    })
}

/// Sine and cosine of a quarter-turn-exact constant angle, as scalars.
pub(crate) fn angle_sin_cos<S: Scalar>(angle: Angle) -> (S, S) {
    let (s, co) = angle.sin_cos();
    (c(s), c(co))
}

/// The rotation `RotX(alpha) RotZ(theta)` of one step, as sines and cosines.
struct StepRotation<S> {
    sin_alpha: S,
    cos_alpha: S,
    sin_theta: S,
    cos_theta: S,
}

impl<S: Scalar> StepRotation<S> {
    /// Parent coordinates -> child coordinates: `RotZ(theta)^T RotX(alpha)^T v`.
    fn to_child(&self, v: &Vector3<S>) -> Vector3<S> {
        let (sa, ca, st, ct) = (
            &self.sin_alpha,
            &self.cos_alpha,
            &self.sin_theta,
            &self.cos_theta,
        );
        let y = ca.clone() * v.y.clone() + sa.clone() * v.z.clone();
        let z = ca.clone() * v.z.clone() - sa.clone() * v.y.clone();
        Vector3::new(
            ct.clone() * v.x.clone() + st.clone() * y.clone(),
            ct.clone() * y - st.clone() * v.x.clone(),
            z,
        )
    }

    /// Child coordinates -> parent coordinates: `RotX(alpha) RotZ(theta) v`.
    fn to_parent(&self, v: &Vector3<S>) -> Vector3<S> {
        let (sa, ca, st, ct) = (
            &self.sin_alpha,
            &self.cos_alpha,
            &self.sin_theta,
            &self.cos_theta,
        );
        let x = ct.clone() * v.x.clone() - st.clone() * v.y.clone();
        let y = st.clone() * v.x.clone() + ct.clone() * v.y.clone();
        Vector3::new(
            x,
            ca.clone() * y.clone() - sa.clone() * v.z.clone(),
            sa.clone() * y + ca.clone() * v.z.clone(),
        )
    }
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
    fn gyroscopic(&self, j: &Matrix3<f64>) -> Vector3<S> {
        let p = self;
        let (jxx, jyy, jzz, jxy, jxz, jyz) = (
            j[(0, 0)],
            j[(1, 1)],
            j[(2, 2)],
            j[(0, 1)],
            j[(0, 2)],
            j[(1, 2)],
        );
        let term = |k: f64, v: &S| c::<S>(k) * v.clone();
        Vector3::new(
            term(jxz, &p.xy) + term(jyz, &(p.yy.clone() - p.zz.clone())) + term(jzz - jyy, &p.yz)
                - term(jxy, &p.xz),
            term(jxy, &p.yz) + term(jxz, &(p.zz.clone() - p.xx.clone())) + term(jxx - jzz, &p.xz)
                - term(jyz, &p.xy),
            term(jyz, &p.xz) + term(jxy, &(p.xx.clone() - p.yy.clone())) + term(jyy - jxx, &p.xy)
                - term(jxz, &p.yz),
        )
    }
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
            sin_alpha: sin_alpha.clone(),
            cos_alpha: cos_alpha.clone(),
            sin_theta,
            cos_theta,
        };
        // Origin of this frame in the parent frame.
        let p = Vector3::new(c(step.a), -(sin_alpha * d.clone()), cos_alpha * d);
        let w_parent = named(rotation.to_child(&w), &format!("wp{link}"));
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
        w = named(w, &format!("w{link}"));
        wd = named(wd, &format!("wd{link}"));
        vd = named(vd, &format!("vd{link}"));
        let products = VelocityProducts::of(&w, link);
        u = products.angular_operator(&wd, link);

        let body = &step.body;
        let ms = constant_vector::<S>(&body.first_moment);
        let j = constant_matrix::<S>(&body.inertia_at_origin);
        let force = vd.clone() * c::<S>(body.mass) + mat_vec(&u, &ms);
        let moment =
            mat_vec(&j, &wd) + products.gyroscopic(&body.inertia_at_origin) + cross(&ms, &vd);
        forces.push(named(force, &format!("fi{link}")));
        moments.push(named(moment, &format!("ni{link}")));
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
                let f_child = named(r.to_parent(&f), &format!("fc{link}"));
                let m_child = r.to_parent(&m) + cross(&offsets[i + 1], &f_child);
                (f_child, m_child)
            }
            None => (Vector3::zeros(), Vector3::zeros()),
        };
        f = named(forces[i].clone() + f_child, &format!("f{link}"));
        m = named(moments[i].clone() + m_child, &format!("n{link}"));
        joint_torques[i] = match chain.steps[i].kind {
            JointKind::Revolute => m.z.clone(),
            JointKind::Prismatic => f.z.clone(),
        };
    }

    // The base link and the first joint's link, in {0}.
    let f1 = named(rotations[0].to_parent(&f), "f01");
    let mut base_force = f1.clone();
    let mut base_moment = rotations[0].to_parent(&m) + cross(&offsets[0], &f1);
    if let Some(base) = &chain.base {
        let vd0 = constant_vector::<S>(&-chain.gravity);
        base_force += vd0.clone() * c::<S>(base.mass);
        base_moment += cross(&constant_vector(&base.first_moment), &vd0);
    }
    // What the robot exerts on the sensor is the opposite of what holds it up; then move the
    // moment to the origin of {S} and express both in {S}.
    let force0 = -base_force;
    let moment_at_sensor = -base_moment - cross(&constant_vector(&chain.sensor_origin), &force0);
    let r_t = constant_matrix::<S>(&chain.sensor_rotation.transpose());
    Dynamics {
        force: mat_vec(&r_t, &force0),
        torque: mat_vec(&r_t, &moment_at_sensor),
        joint_torques,
    }
}

/// sin and cos of `q + offset`: exact permutations of sin q, cos q for quarter-turn offsets.
fn joint_sin_cos<S: Scalar>(q: &S, offset: Angle, link: usize) -> (S, S) {
    let name = |s: S, what: &str| s.named(|| format!("{what}{link}"));
    let (s, co) = match offset.quarter_turns() {
        Some(_) => q.sin_cos(),
        None => (q.clone() + c(offset.radians())).sin_cos(),
    };
    let (s, co) = (name(s, "s"), name(co, "c"));
    match offset.quarter_turns() {
        Some(1) => (co, -s),
        Some(2) => (-s, -co),
        Some(3) => (-co, s),
        _ => (s, co),
    }
}

/// The f64 reference: base wrench (force, torque in {S}) and joint torques.
pub fn reference(chain: &Chain, q: &[f64], qd: &[f64], qdd: &[f64]) -> Dynamics<f64> {
    inverse_dynamics(chain, q, qd, qdd)
}
