//! Where a single contact force acts: the compensated wrench gives the force's line of action;
//! the links' capsules (from the robot file, placed by the generated `capsules(q)`) give the
//! point of the robot's surface it passes through.

use crate::Wrench;
use nalgebra::Vector3;

/// A link's outer surface: the points within `radius` of the segment `from`-`to`, in {S}.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    pub from: [f64; 3],
    pub to: [f64; 3],
    pub radius: f64,
}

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
    let f = wrench.force;
    let norm2 = f.norm_squared();
    if !(norm2.is_finite() && norm2 > min_force * min_force && norm2 > 0.0) {
        return None;
    }
    Some(LineOfAction {
        point: f.cross(&wrench.torque) / norm2,
        direction: f / norm2.sqrt(),
    })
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

fn v(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// Smallest s at which p + s u enters the capsule (u a unit vector), if it does.
fn entry(p: &Vector3<f64>, u: &Vector3<f64>, capsule: &Capsule) -> Option<f64> {
    let (a, b, r) = (v(capsule.from), v(capsule.to), capsule.radius);
    let d = b - a;
    let length2 = d.norm_squared();
    let mut best: Option<f64> = None;
    let mut consider = |s: f64| {
        if s.is_finite() && best.map_or(true, |b| s < b) {
            best = Some(s);
        }
    };
    // The cylinder between the end caps.
    if length2 > 0.0 {
        let m = p - a;
        let u_perp = u - d * (u.dot(&d) / length2);
        let m_perp = m - d * (m.dot(&d) / length2);
        let qa = u_perp.norm_squared();
        let qb = 2.0 * m_perp.dot(&u_perp);
        let qc = m_perp.norm_squared() - r * r;
        let disc = qb * qb - 4.0 * qa * qc;
        if qa > 1e-15 && disc >= 0.0 {
            let s = (-qb - disc.sqrt()) / (2.0 * qa);
            let t = (m + u * s).dot(&d) / length2;
            if (0.0..=1.0).contains(&t) {
                consider(s);
            }
        }
    }
    // The two spherical caps, where they are the outer surface.
    for (centre, outside) in [(a, -1.0), (b, 1.0)] {
        let m = p - centre;
        let half_b = m.dot(u);
        let disc = half_b * half_b - (m.norm_squared() - r * r);
        if disc >= 0.0 {
            let s = -half_b - disc.sqrt();
            let x = p + u * s;
            let t = if length2 > 0.0 {
                (x - a).dot(&d) / length2
            } else {
                0.0
            };
            let beyond = if outside < 0.0 { t <= 0.0 } else { t >= 1.0 };
            if beyond || length2 == 0.0 {
                consider(s);
            }
        }
    }
    best
}

/// The capsule surface point nearest the line, and the line's distance from the surface.
fn nearest(p: &Vector3<f64>, u: &Vector3<f64>, capsule: &Capsule) -> (Vector3<f64>, f64) {
    let (a, b, r) = (v(capsule.from), v(capsule.to), capsule.radius);
    let d = b - a;
    // Distance^2 from the line to a + t d is quadratic in t: minimise over [0, 1].
    let w = a - p;
    let d_perp = d - u * u.dot(&d);
    let w_perp = w - u * u.dot(&w);
    let denominator = d_perp.norm_squared();
    let t = if denominator > 0.0 {
        (-w_perp.dot(&d_perp) / denominator).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let on_axis = a + d * t;
    let to_line = (on_axis - p) - u * u.dot(&(on_axis - p));
    let gap = to_line.norm();
    let outward = if gap > 0.0 {
        -to_line / gap
    } else {
        Vector3::zeros()
    };
    (on_axis + outward * r, (gap - r).max(0.0))
}

/// The contact point of a single force: where its line of action, followed along the force,
/// first enters a link's capsule (the force comes from outside the robot). If the line meets
/// none, the capsule surface point nearest the line. `None` without capsules or without a
/// force of at least `min_force` newtons.
pub fn locate_contact(
    wrench: &Wrench,
    capsules: &[Option<Capsule>],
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
            Some(Capsule {
                from: [0.0, 0.0, 0.0],
                to: [0.0, 0.0, 1.0],
                radius: 0.1,
            }),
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

    #[test]
    fn the_first_surface_along_the_force_wins() {
        // Two parallel capsules; a push along +x meets the one at x = -1 first.
        let capsules = [
            Some(Capsule {
                from: [1.0, 0.0, 0.0],
                to: [1.0, 0.0, 1.0],
                radius: 0.1,
            }),
            Some(Capsule {
                from: [-1.0, 0.0, 0.0],
                to: [-1.0, 0.0, 1.0],
                radius: 0.1,
            }),
        ];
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
    fn a_line_that_misses_gives_the_nearest_surface_point() {
        let capsules = [Some(Capsule {
            from: [0.0, 0.0, 0.0],
            to: [0.0, 0.0, 1.0],
            radius: 0.1,
        })];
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
}
