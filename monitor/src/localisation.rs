//! Where a single contact force acts: the compensated wrench gives the force's line of action;
//! the links' capsules (from the robot file, placed by the generated `capsules(q)`) give the
//! point of the robot's surface it passes through.

use crate::surface::{entry, nearest, Sheet};
use crate::{Capsule, JointAxis, Wrench};
use dh_core::math::sqrt;
use dh_core::segment_distance;
use nalgebra::{Matrix3, Vector3};

/// The line a single force acts along.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineOfAction {
    /// The point of the line nearest the origin of {S}.
    pub point: Vector3<f64>,
    /// Unit vector along the force.
    pub direction: Vector3<f64>,
}

/// The force's line of action, if the force is large enough to define one (`min_force`, N).
/// A single force F at p gives the moment M = p x F about the origin; the line is
/// {F x M / |F|^2 + s F}.
pub fn line_of_action(wrench: &Wrench, min_force: f64) -> Option<LineOfAction> {
    let (w, scale) = well_scaled(wrench)?;
    let f = w.force;
    let norm2 = f.norm_squared();
    if !(norm2 > 0.0 && sqrt(norm2) * scale > min_force) {
        return None;
    }
    // The line does not depend on the wrench's scale.
    let line = LineOfAction {
        point: f.cross(&w.moment) / norm2,
        direction: f / sqrt(norm2),
    };
    (line
        .point
        .iter()
        .chain(line.direction.iter())
        .all(|v| v.is_finite()))
    .then_some(line)
}

/// The wrench itself when its force's squares are finite and normal, else the wrench divided
/// by its largest force component (so that a 1e200 N force or a 1e-200 N one has a line and a
/// fit like any other), with the factor; `None` for a wrench that is not finite or has no
/// force.
fn well_scaled(wrench: &Wrench) -> Option<(Wrench, f64)> {
    if !wrench.is_finite() {
        return None;
    }
    let norm2 = wrench.force.norm_squared();
    if norm2.is_normal() && norm2.is_finite() {
        return Some((*wrench, 1.0));
    }
    let scale = wrench.force.amax();
    if scale == 0.0 {
        return None;
    }
    let scaled = *wrench / scale;
    scaled.is_finite().then_some((scaled, scale))
}

/// Where the contact most likely is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactEstimate {
    /// Index into the capsules (joint i moves link i + 1).
    pub link: usize,
    /// The contact point on the capsule's surface, in {S}.
    pub point: Vector3<f64>,
    /// Whether the line of action meets the capsule; otherwise `point` is the capsule's
    /// surface point nearest the line, and `distance` how far the line passes from it.
    pub on_surface: bool,
    pub distance: f64,
    pub line: LineOfAction,
}

/// The contact point of a single force: where its line of action, followed along the force,
/// first enters a link's capsule (the force comes from outside the robot). If the line meets
/// none, the capsule surface point nearest the line. `None` without capsules or without a
/// force of at least `min_force` newtons.
pub fn locate_contact<const L: usize>(
    wrench: &Wrench,
    capsules: &[Option<Capsule>; L],
    min_force: f64,
) -> Option<ContactEstimate> {
    let line = line_of_action(wrench, min_force)?;
    let (p, u) = (line.point, line.direction);
    let hit = capsules
        .iter()
        .enumerate()
        .filter_map(|(i, c)| c.as_ref().and_then(|c| entry(&p, &u, c)).map(|s| (i, s)))
        .min_by(|x, y| x.1.total_cmp(&y.1));
    if let Some((link, s)) = hit {
        return Some(ContactEstimate {
            link,
            point: p + u * s,
            on_surface: true,
            distance: 0.0,
            line,
        });
    }
    capsules
        .iter()
        .enumerate()
        .filter_map(|(i, c)| c.as_ref().map(|c| (i, nearest(&p, &u, c))))
        .min_by(|x, y| x.1 .1.total_cmp(&y.1 .1))
        .map(|(link, (point, distance))| ContactEstimate {
            link,
            point,
            on_surface: false,
            distance,
            line,
        })
}

/// A single contact fitted to a wrench: the point of the robot's surface and the force there
/// that explain the wrench best.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactFit {
    /// Index into the capsules (joint i moves link i + 1).
    pub link: usize,
    /// The contact point on the capsule's surface, in {S}.
    pub point: Vector3<f64>,
    /// The surface's outward normal there.
    pub normal: Vector3<f64>,
    /// The force at `point` that fits best (in the wrench's units: N, or N*s for an impulse).
    pub force: Vector3<f64>,
    /// What that force leaves unexplained: |[F; p x F] - wrench|, force and moment alike
    /// (with [`fit_contact_with_joints`], the joints' weighted misses too).
    pub misfit: f64,
}

/// How far back along the force a pusher's path is checked for other links, m.
const APPROACH_LENGTH: f64 = 3.0;

/// What the drives saw of a contact, for a fit that explains it as well as the base wrench:
/// the joints' external torque (the generalised-momentum observer's, [`crate::JointMonitor`]),
/// integrated over the same interval as the wrench (or at the same instant, for a wrench
/// rather than an impulse).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointImpulse<const L: usize> {
    /// Each joint's axis at the contact's pose; joint i moves capsule i and the later ones.
    /// The directions are unit vectors (a longer one would scale that joint's row).
    pub axes: [JointAxis; L],
    /// Each joint's external torque (N*m, N for a prismatic joint), or its impulse (N*m*s,
    /// N*s).
    pub impulse: [f64; L],
    /// How much each joint's row weighs against a wrench component: the wrench's noise over
    /// the joint's (a joint measured ten times better than the sensor weighs 10). Zero leaves
    /// a joint out.
    pub weight: [f64; L],
}

/// The force F at p that best explains the wrench (f, m): least squares of
/// |F - f|^2 + |p x F - m|^2, whose normal matrix (1 + |p|^2) I - p p^T has the inverse
/// (I + p p^T) / (1 + |p|^2). With joint torques, their rows join it: a force on capsule
/// `link` gives joints up to `link` the torque g_i . F and the later ones none.
fn best_force<const L: usize>(
    p: &Vector3<f64>,
    f: &Vector3<f64>,
    m: &Vector3<f64>,
    link: usize,
    joints: Option<&JointImpulse<L>>,
) -> (Vector3<f64>, f64) {
    let rhs = f + m.cross(p);
    let Some(joints) = joints else {
        let force = (rhs + p * p.dot(&rhs)) / (1.0 + p.norm_squared());
        let misfit = sqrt((force - f).norm_squared() + (p.cross(&force) - m).norm_squared());
        return (force, misfit);
    };
    let mut normal = Matrix3::identity() * (1.0 + p.norm_squared()) - p * p.transpose();
    let mut rhs = rhs;
    let mut levers = [Vector3::zeros(); L];
    for (i, lever) in levers.iter_mut().enumerate().take(link + 1) {
        let w2 = joints.weight[i] * joints.weight[i];
        *lever = joints.axes[i].lever(p);
        normal += *lever * lever.transpose() * w2;
        rhs += *lever * (joints.impulse[i] * w2);
    }
    // Positive definite (the identity's part alone is): Cramer's rule, by cofactors.
    let cofactors = Matrix3::from_fn(|r, c| {
        let (r1, r2, c1, c2) = ((r + 1) % 3, (r + 2) % 3, (c + 1) % 3, (c + 2) % 3);
        normal[(r1, c1)] * normal[(r2, c2)] - normal[(r1, c2)] * normal[(r2, c1)]
    });
    let determinant = normal.row(0).dot(&cofactors.row(0));
    // Symmetric: the adjugate (the cofactors' transpose) is the cofactor matrix itself.
    let force = cofactors * rhs / determinant;
    let joint_misfit: f64 = (0..L)
        .map(|i| {
            let miss = joints.weight[i] * (levers[i].dot(&force) - joints.impulse[i]);
            miss * miss
        })
        .sum();
    let misfit =
        sqrt((force - f).norm_squared() + (p.cross(&force) - m).norm_squared() + joint_misfit);
    (force, misfit)
}

/// The single contact that explains a wrench (or an impulse wrench) best: the point of the
/// capsules' surface and the force there whose wrench about the origin of {S} is nearest to
/// it, among the points that a pusher can reach (the point and 3 m of the path it comes in
/// along, against the force, clear of every other capsule) and forces that push into the
/// surface. Points along the line of action explain a wrench equally well; of those, this is
/// the one the pusher meets first. Unlike [`locate_contact`], which follows the line of action to the
/// first surface it meets, this uses all six components (a single force has no moment along
/// itself), so noise moves it less; force and moment weigh alike, as for a sensor with the
/// same noise in N and N*m. `None` without capsules or below `min_force`.
pub fn fit_contact<const L: usize>(
    wrench: &Wrench,
    capsules: &[Option<Capsule>; L],
    min_force: f64,
) -> Option<ContactFit> {
    fit_contact_on(wrench, capsules, &[true; L], min_force)
}

/// [`fit_contact`] with the contact on one of the links marked in `candidates` (every capsule
/// still blocks a pusher's path): for when another signal, such as the joint residual
/// ([`crate::JointMonitor::isolated_link`]), tells which link was touched.
pub fn fit_contact_on<const L: usize>(
    wrench: &Wrench,
    capsules: &[Option<Capsule>; L],
    candidates: &[bool; L],
    min_force: f64,
) -> Option<ContactFit> {
    fit(wrench, capsules, candidates, min_force, None)
}

/// [`fit_contact_on`] with the joints' torques: the single force on the candidate links'
/// capsules that explains the base wrench and the joints' external torques together
/// ([`JointImpulse`], each joint weighed by its noise against the sensor's). Where a joint is
/// measured better than the sensor, its row holds the point where the wrench's noise would
/// move it; and a later joint's torque counts against the earlier links, which cannot give it
/// any. `None` as for [`fit_contact_on`], or if a joint's values are not finite.
pub fn fit_contact_with_joints<const L: usize>(
    wrench: &Wrench,
    joints: &JointImpulse<L>,
    capsules: &[Option<Capsule>; L],
    candidates: &[bool; L],
    min_force: f64,
) -> Option<ContactFit> {
    let finite = joints
        .impulse
        .iter()
        .chain(&joints.weight)
        .all(|v| v.is_finite())
        && joints.axes.iter().all(|a| {
            a.point
                .iter()
                .chain(a.direction.iter())
                .all(|v| v.is_finite())
        });
    if !finite {
        return None;
    }
    fit(wrench, capsules, candidates, min_force, Some(joints))
}

fn fit<const L: usize>(
    wrench: &Wrench,
    capsules: &[Option<Capsule>; L],
    candidates: &[bool; L],
    min_force: f64,
    joints: Option<&JointImpulse<L>>,
) -> Option<ContactFit> {
    let (w, scale) = well_scaled(wrench)?;
    if scale != 1.0 {
        // Fitted at unit scale: the fit is linear in the wrench (and the joints' torques).
        let scaled = joints.map(|j| JointImpulse {
            impulse: j.impulse.map(|x| x / scale),
            ..*j
        });
        let mut fit = fit(&w, capsules, candidates, min_force / scale, scaled.as_ref())?;
        fit.force *= scale;
        fit.misfit *= scale;
        return (fit.force.iter().all(|v| v.is_finite()) && fit.misfit.is_finite()).then_some(fit);
    }
    let (f, m) = (wrench.force, wrench.moment);
    if !(f.norm() > min_force && f.norm() > 0.0) {
        return None;
    }
    // No allocation. About 0.2 ms for the KUKA (benches/collision.rs): run it once, when a
    // contact's impulse is complete, not every cycle.
    let search = Search {
        sheets: capsules.map(|c| c.as_ref().and_then(Sheet::new)),
        force: f,
        moment: m,
        joints,
    };
    let mut best_per_link: [Option<Cell>; L] = [None; L];
    for (link, sheet) in search.sheets.iter().enumerate() {
        if let Some(sheet) = sheet.as_ref().filter(|_| candidates[link]) {
            best_per_link[link] = search.coarse(link, sheet);
        }
    }
    // Refine the best cells of the two best links by shrinking pattern search, then keep the
    // better: the coarse grid may rank two links' minima wrongly.
    let mut ranked: [(f64, usize); L] = core::array::from_fn(|i| (misfit_of(&best_per_link[i]), i));
    // Ties keep link order, as a stable sort would (core has only the unstable one).
    ranked.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut best: Option<Cell> = None;
    for (link, cell) in ranked
        .iter()
        .take(2)
        .filter_map(|&(_, i)| best_per_link[i].map(|b| (i, b)))
    {
        let Some(sheet) = search.sheets[link].as_ref() else {
            continue;
        };
        best = better(best, search.refine(link, sheet, cell));
    }
    best.map(|b| b.0)
}

/// Grid cells along and around each capsule's sheet in the coarse search.
const ALONG: usize = 24;
const AROUND: usize = 24;

/// A candidate fit with where it lies on its sheet: along, and the angle around.
type Cell = (ContactFit, f64, f64);

fn misfit_of(cell: &Option<Cell>) -> f64 {
    cell.as_ref().map_or(f64::INFINITY, |c| c.0.misfit)
}

/// The better of the best so far and a candidate (the earlier on a tie).
fn better(best: Option<Cell>, candidate: Cell) -> Option<Cell> {
    match best {
        Some(b) if b.0.misfit <= candidate.0.misfit => Some(b),
        _ => Some(candidate),
    }
}

/// What a contact fit searches over: the links' sheets and the wrench (and the joints'
/// impulse) to explain.
struct Search<'a, const L: usize> {
    sheets: [Option<Sheet>; L],
    force: Vector3<f64>,
    moment: Vector3<f64>,
    joints: Option<&'a JointImpulse<L>>,
}

impl<const L: usize> Search<'_, L> {
    /// A candidate that fits better than `to_beat`, pushes into the surface and can be
    /// reached.
    fn evaluate(
        &self,
        link: usize,
        sheet: &Sheet,
        s: f64,
        around: Vector3<f64>,
        to_beat: f64,
    ) -> Option<ContactFit> {
        let (point, normal) = sheet.at_around(s, around);
        let (force, misfit) = best_force(&point, &self.force, &self.moment, link, self.joints);
        // Written to refuse NaN too (weights so large that the joints' rows overflow).
        if !(misfit < to_beat && force.dot(&normal) < 0.0) {
            return None;
        }
        // The pusher comes in along the force: the point and the path before it keep clear
        // of every other link (its own capsule is convex and pushed into, so the path leaves it).
        let approach = point - force.normalize() * APPROACH_LENGTH;
        let reachable = self.sheets.iter().enumerate().all(|(i, other)| {
            i == link
                || other
                    .as_ref()
                    .is_none_or(|o| segment_distance(&point, &approach, &o.a, &o.b) >= o.radius)
        });
        reachable.then_some(ContactFit {
            link,
            point,
            normal,
            force,
            misfit,
        })
    }

    /// The best cell of a link's coarse grid.
    fn coarse(&self, link: usize, sheet: &Sheet) -> Option<Cell> {
        let mut link_best = None;
        let arounds: [Vector3<f64>; AROUND] = core::array::from_fn(|j| {
            sheet.around(core::f64::consts::TAU * j as f64 / AROUND as f64)
        });
        for i in 0..=ALONG {
            let s = sheet.span() * i as f64 / ALONG as f64;
            for (j, around) in arounds.iter().enumerate() {
                if let Some(fit) = self.evaluate(link, sheet, s, *around, misfit_of(&link_best)) {
                    let phi = core::f64::consts::TAU * j as f64 / AROUND as f64;
                    link_best = better(link_best, (fit, s, phi));
                }
            }
        }
        link_best
    }

    /// A cell refined by shrinking pattern search, down to steps of a micrometre and a
    /// microradian.
    fn refine(&self, link: usize, sheet: &Sheet, (fit, mut s, mut phi): Cell) -> Cell {
        let mut current = fit;
        let (mut ds, mut dphi) = (
            sheet.span() / ALONG as f64,
            core::f64::consts::TAU / AROUND as f64,
        );
        while ds > 1e-6 || dphi > 1e-6 {
            let mut moved = false;
            for (ks, kp) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
                let (s2, p2) = ((s + ks * ds).clamp(0.0, sheet.span()), phi + kp * dphi);
                if let Some(fit) = self.evaluate(link, sheet, s2, sheet.around(p2), current.misfit)
                {
                    (current, s, phi, moved) = (fit, s2, p2, true);
                }
            }
            if !moved {
                ds *= 0.5;
                dphi *= 0.5;
            }
        }
        (current, s, phi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wrench_of_force_at(force: Vector3<f64>, at: Vector3<f64>) -> Wrench {
        Wrench::new(force, at.cross(&force))
    }

    #[test]
    fn line_of_action_passes_through_the_point_of_application() {
        let at = Vector3::new(0.3, -0.2, 1.1);
        let force = Vector3::new(-40.0, 10.0, 5.0);
        let line = line_of_action(&wrench_of_force_at(force, at), 1.0).unwrap();
        let off_line = (at - line.point) - line.direction * line.direction.dot(&(at - line.point));
        assert!(off_line.norm() < 1e-12);
        assert!(
            line.point.dot(&line.direction).abs() < 1e-12,
            "nearest point is perpendicular"
        );
        assert!(line_of_action(&Wrench::ZERO, 1.0).is_none());
    }

    #[test]
    fn finds_the_point_where_a_push_enters_the_surface() {
        // A vertical capsule on the z axis, radius 0.1; pushed horizontally at height 0.5.
        let capsules = [
            None,
            Some(Capsule::new([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1)),
        ];
        let contact = Vector3::new(0.1, 0.0, 0.5);
        let est = locate_contact(
            &wrench_of_force_at(Vector3::new(-50.0, 0.0, 0.0), contact),
            &capsules,
            1.0,
        )
        .unwrap();
        assert_eq!(est.link, 1);
        assert!(est.on_surface);
        assert!((est.point - contact).norm() < 1e-12, "{:?}", est.point);
        // Pushing down on the top cap.
        let top = Vector3::new(0.0, 0.0, 1.1);
        let est = locate_contact(
            &wrench_of_force_at(Vector3::new(0.0, 0.0, -80.0), top),
            &capsules,
            1.0,
        )
        .unwrap();
        assert!((est.point - top).norm() < 1e-12, "{:?}", est.point);
    }

    /// Upright capsules at x = 1 and x = -1, radius 0.1.
    fn two_parallel_capsules() -> [Option<Capsule>; 2] {
        [1.0, -1.0].map(|x| Some(Capsule::new([x, 0.0, 0.0], [x, 0.0, 1.0], 0.1)))
    }

    #[test]
    fn the_first_surface_along_the_force_wins() {
        // Two parallel capsules; a push along +x meets the one at x = -1 first.
        let capsules = two_parallel_capsules();
        let est = locate_contact(
            &wrench_of_force_at(Vector3::new(30.0, 0.0, 0.0), Vector3::new(-1.1, 0.0, 0.4)),
            &capsules,
            1.0,
        )
        .unwrap();
        assert_eq!(est.link, 1);
        assert!((est.point - Vector3::new(-1.1, 0.0, 0.4)).norm() < 1e-12);
    }

    #[test]
    fn non_finite_wrenches_give_nothing_and_any_finite_scale_works() {
        let capsules = two_parallel_capsules();
        let at = Vector3::new(-1.1, 0.0, 0.4);
        let mut nan = wrench_of_force_at(Vector3::new(30.0, 0.0, 0.0), at);
        nan.moment.y = f64::NAN;
        let mut infinite = nan;
        infinite.moment.y = f64::INFINITY;
        for bad in [nan, infinite] {
            assert!(line_of_action(&bad, 1.0).is_none());
            assert!(locate_contact(&bad, &capsules, 1.0).is_none());
            assert!(fit_contact(&bad, &capsules, 1.0).is_none());
        }
        // 1e200 N overflows |F|^2, 1e-200 N underflows it: the same point either way.
        for magnitude in [1e200, 1e-200] {
            let w = wrench_of_force_at(Vector3::new(magnitude, 0.0, 0.0), at);
            let located = locate_contact(&w, &capsules, 0.0).expect("a huge or tiny push");
            assert_eq!(located.link, 1);
            assert!((located.point - at).norm() < 1e-9, "{:?}", located.point);
            let fit = fit_contact(&w, &capsules, 0.0).expect("a huge or tiny push");
            assert_eq!(fit.link, 1);
            assert!((fit.point - at).norm() < 1e-6, "{:?}", fit.point);
            assert!(
                (fit.force.x / magnitude - 1.0).abs() < 1e-6,
                "{:?}",
                fit.force
            );
        }
        // The minimum force still applies to the real magnitude.
        let big = wrench_of_force_at(Vector3::new(1e200, 0.0, 0.0), at);
        assert!(locate_contact(&big, &capsules, 1e201).is_none());
    }

    #[test]
    fn a_line_that_misses_gives_the_nearest_surface_point() {
        let capsules = [Some(Capsule::new([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1))];
        // A vertical force along the line x = 0.3, y = 0.
        let est = locate_contact(
            &wrench_of_force_at(Vector3::new(0.0, 0.0, -20.0), Vector3::new(0.3, 0.0, 0.5)),
            &capsules,
            1.0,
        )
        .unwrap();
        assert!(!est.on_surface);
        assert!((est.distance - 0.2).abs() < 1e-12);
        assert!((est.point.x - 0.1).abs() < 1e-12 && est.point.y.abs() < 1e-12);
    }

    #[test]
    fn the_fit_finds_an_exact_contact_and_resists_noise_better_than_the_line() {
        let capsules = [
            Some(Capsule::new([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1)),
            Some(Capsule::new([0.0, 0.0, 1.0], [1.0, 0.0, 1.5], 0.08)),
        ];
        // On the second capsule's cylinder, pushing in at 20 degrees from the normal.
        let sheet = Sheet::new(capsules[1].as_ref().unwrap()).unwrap();
        let (point, normal) = sheet.at(0.05 * core::f64::consts::PI + 0.6, 1.0);
        let tangent = normal.cross(&sheet.axis);
        let force =
            (-normal * 20f64.to_radians().cos() + tangent * 20f64.to_radians().sin()) * 100.0;
        let exact = wrench_of_force_at(force, point);
        let fit = fit_contact(&exact, &capsules, 1.0).unwrap();
        assert_eq!(fit.link, 1);
        assert!(
            (fit.point - point).norm() < 1e-6,
            "{:?} vs {point:?}",
            fit.point
        );
        assert!((fit.force - force).norm() < 1e-4 && fit.misfit < 1e-4);
        // Deterministic "noise" of 3 N and 3 N*m on each axis, in every sign pattern: on
        // average the fit lands nearer than the line's entry point.
        let (mut fit_error, mut line_error) = (0.0, 0.0);
        for pattern in 0..64u32 {
            let noise: [f64; 6] =
                core::array::from_fn(|k| if pattern >> k & 1 == 1 { 3.0 } else { -3.0 });
            let noisy = exact + Wrench::from_array(noise);
            fit_error += (fit_contact(&noisy, &capsules, 1.0).unwrap().point - point).norm();
            line_error += (locate_contact(&noisy, &capsules, 1.0).unwrap().point - point).norm();
        }
        assert!(fit_error < line_error, "fit {fit_error} line {line_error}");
        assert!(fit_contact(&Wrench::ZERO, &capsules, 1.0).is_none());
        assert!(fit_contact(&exact, &[None, None], 1.0).is_none());
    }

    /// A vertical link 0 (joint 0 about z through the origin) and a horizontal link 1 (joint 1
    /// about y through the top of link 0).
    fn two_link_arm() -> ([Option<Capsule>; 2], [JointAxis; 2]) {
        (
            [
                Some(Capsule::new([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1)),
                Some(Capsule::new([0.0, 0.0, 1.0], [1.0, 0.0, 1.0], 0.08)),
            ],
            [
                JointAxis::new([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], true),
                JointAxis::new([0.0, 0.0, 1.0], [0.0, 1.0, 0.0], true),
            ],
        )
    }

    /// The joints' torques of a force at `at` on capsule `link`: joints up to it take their
    /// moment about their axis.
    fn joint_torques_of(
        axes: &[JointAxis; 2],
        link: usize,
        force: Vector3<f64>,
        at: Vector3<f64>,
    ) -> [f64; 2] {
        core::array::from_fn(|i| {
            if i <= link {
                axes[i].direction.dot(&(at - axes[i].point).cross(&force))
            } else {
                0.0
            }
        })
    }

    #[test]
    fn the_joints_torques_move_a_noisy_fit_to_the_contact() {
        let (capsules, axes) = two_link_arm();
        // On top of link 1, 0.3 m out, pushed down and sideways.
        let (force, at) = (
            Vector3::new(20.0, 30.0, -90.0),
            Vector3::new(0.3, 0.0, 1.08),
        );
        let exact = wrench_of_force_at(force, at);
        let joints = JointImpulse {
            axes,
            impulse: joint_torques_of(&axes, 1, force, at),
            weight: [10.0; 2],
        };
        // The torques by hand: joint 0 takes (p x F).z = 0.3 * 30, joint 1 the moment about y
        // through (0, 0, 1): 0.08 * 20 - 0.3 * (-90).
        assert!((joints.impulse[0] - 9.0).abs() < 1e-12);
        assert!((joints.impulse[1] - 28.6).abs() < 1e-12);
        let fit = fit_contact_with_joints(&exact, &joints, &capsules, &[true; 2], 1.0).unwrap();
        assert_eq!(fit.link, 1);
        assert!((fit.point - at).norm() < 1e-6, "{:?}", fit.point);
        assert!((fit.force - force).norm() < 1e-4 && fit.misfit < 1e-4);
        // With no weight on the joints, the base wrench's fit.
        let unweighted = JointImpulse {
            weight: [0.0; 2],
            ..joints
        };
        let noisy = exact + Wrench::from_array([4.0, -4.0, 4.0, -4.0, 4.0, 4.0]);
        let a = fit_contact_with_joints(&noisy, &unweighted, &capsules, &[true; 2], 1.0).unwrap();
        let b = fit_contact_on(&noisy, &capsules, &[true; 2], 1.0).unwrap();
        assert_eq!(a.link, b.link);
        assert!((a.point - b.point).norm() < 1e-9 && (a.misfit - b.misfit).abs() < 1e-9);
        // Noise of 4 N and 4 N*m on every axis of the wrench in every sign pattern, the joints'
        // torques measured ten times better: the joints bring the fits nearer, on the right
        // link every time.
        let (mut with, mut without) = ((0.0, 0), (0.0, 0));
        for pattern in 0..64u32 {
            let noise: [f64; 6] =
                core::array::from_fn(|k| if pattern >> k & 1 == 1 { 4.0 } else { -4.0 });
            let noisy = exact + Wrench::from_array(noise);
            let a = fit_contact_with_joints(&noisy, &joints, &capsules, &[true; 2], 1.0).unwrap();
            let b = fit_contact(&noisy, &capsules, 1.0).unwrap();
            with = (
                with.0 + (a.point - at).norm(),
                with.1 + usize::from(a.link == 1),
            );
            without = (
                without.0 + (b.point - at).norm(),
                without.1 + usize::from(b.link == 1),
            );
        }
        assert!(
            with.0 < 0.5 * without.0,
            "with {with:?} without {without:?}"
        );
        assert_eq!(with.1, 64, "with {with:?} without {without:?}");
    }

    #[test]
    fn a_later_joints_torque_rules_out_the_earlier_link() {
        let (capsules, axes) = two_link_arm();
        // On the side of link 0, pushed along -y, just below link 1.
        let (force, at) = (Vector3::new(0.0, -50.0, 0.0), Vector3::new(0.0, 0.1, 0.85));
        let exact = wrench_of_force_at(force, at);
        let on_link_0 = JointImpulse {
            axes,
            impulse: joint_torques_of(&axes, 0, force, at),
            weight: [10.0; 2],
        };
        let fit = fit_contact_with_joints(&exact, &on_link_0, &capsules, &[true; 2], 1.0).unwrap();
        assert_eq!(fit.link, 0);
        assert!((fit.point - at).norm() < 1e-6, "{:?}", fit.point);
        // Joint 1 reports a torque link 0 cannot give it (costing 10 * 5 there): the fit leaves
        // link 0, where the wrench alone is exact, for the point of link 1 that explains both
        // better.
        let joint_1_torque = JointImpulse {
            impulse: [on_link_0.impulse[0], 5.0],
            ..on_link_0
        };
        let fit =
            fit_contact_with_joints(&exact, &joint_1_torque, &capsules, &[true; 2], 1.0).unwrap();
        assert_eq!(fit.link, 1, "{fit:?}");
        // Its force gives joint 1 most of the torque reported.
        let given = axes[1].lever(&fit.point).dot(&fit.force);
        assert!(given > 2.5 && given < 7.5, "{given} {fit:?}");
        // Weights so large that the rows overflow give no fit rather than a non-finite one.
        let huge = JointImpulse {
            weight: [1e300; 2],
            ..on_link_0
        };
        assert!(fit_contact_with_joints(&exact, &huge, &capsules, &[true; 2], 1.0).is_none());
        // Non-finite torques give nothing.
        let nan = JointImpulse {
            impulse: [f64::NAN, 0.0],
            ..on_link_0
        };
        assert!(fit_contact_with_joints(&exact, &nan, &capsules, &[true; 2], 1.0).is_none());
    }

    #[test]
    fn fitted_points_are_reachable_and_pushed_into() {
        // A point of the first capsule inside the second is no contact.
        let capsules = [
            Some(Capsule::new([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1)),
            Some(Capsule::new([0.0, 0.0, 1.0], [0.0, 0.0, 2.0], 0.2)),
        ];
        for (force, at) in [
            (Vector3::new(-40.0, 0.0, 0.0), Vector3::new(0.1, 0.0, 0.5)),
            (Vector3::new(0.0, 30.0, 0.0), Vector3::new(0.0, -0.2, 1.5)),
            (Vector3::new(0.0, 0.0, -50.0), Vector3::new(0.0, 0.0, 2.2)),
        ] {
            let fit = fit_contact(&wrench_of_force_at(force, at), &capsules, 1.0).unwrap();
            assert!((fit.point - at).norm() < 1e-6, "{:?} vs {at:?}", fit.point);
            assert!(fit.force.dot(&fit.normal) < 0.0);
            for (i, c) in capsules.iter().enumerate() {
                if i != fit.link {
                    assert!(!Sheet::new(c.as_ref().unwrap())
                        .unwrap()
                        .contains(&fit.point));
                }
            }
        }
    }

    #[test]
    fn the_fit_also_takes_the_surface_the_pusher_meets_first() {
        // As in the_first_surface_along_the_force_wins: both entry points explain the wrench
        // exactly; the one behind the first capsule cannot be reached.
        let capsules = two_parallel_capsules();
        let at = Vector3::new(-1.1, 0.0, 0.4);
        let fit = fit_contact(
            &wrench_of_force_at(Vector3::new(30.0, 0.0, 0.0), at),
            &capsules,
            1.0,
        )
        .unwrap();
        assert_eq!(fit.link, 1);
        assert!((fit.point - at).norm() < 1e-6, "{:?}", fit.point);
    }
}
