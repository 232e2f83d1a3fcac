//! A link's outer surface as a capsule, and the segment distances that contact localisation
//! and reachability checks are made of.

use crate::math::sqrt;
use nalgebra::Vector3;

/// The points within `radius` of the segment `from`-`to`. In a robot file the end points are
/// in the link's frame; the generated `capsules(q)` returns them in the sensor frame {S}.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    pub from: Vector3<f64>,
    pub to: Vector3<f64>,
    pub radius: f64,
}

impl Capsule {
    #[inline]
    pub const fn new(from: [f64; 3], to: [f64; 3], radius: f64) -> Capsule {
        Capsule {
            from: Vector3::new(from[0], from[1], from[2]),
            to: Vector3::new(to[0], to[1], to[2]),
            radius,
        }
    }

    /// Distance from `p` to the capsule's axis segment (the surface is at `radius`).
    #[inline]
    pub fn axis_distance(&self, p: &Vector3<f64>) -> f64 {
        point_segment_distance(p, &self.from, &self.to)
    }

    /// Distance from `p` to the surface, negative inside.
    #[inline]
    pub fn signed_distance(&self, p: &Vector3<f64>) -> f64 {
        self.axis_distance(p) - self.radius
    }
}

/// The point of the segment `a`-`b` nearest `p` (`a` for a degenerate segment).
pub fn nearest_on_segment(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    let d = b - a;
    let length2 = d.norm_squared();
    if length2.is_nan() || length2 <= 0.0 {
        return *a;
    }
    let t = ((p - a).dot(&d) / length2).clamp(0.0, 1.0);
    a + d * t
}

/// The distance from `p` to the segment `a`-`b`.
pub fn point_segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let gap = p - nearest_on_segment(p, a, b);
    sqrt(gap.norm_squared())
}

/// The distance between the segments `p1`-`q1` and `p2`-`q2` (Ericson, Real-Time Collision
/// Detection, 5.1.9).
pub fn segment_distance(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let (s, t) = if a <= f64::EPSILON && e <= f64::EPSILON {
        (0.0, 0.0)
    } else if a <= f64::EPSILON {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= f64::EPSILON {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denominator = a * e - b * b;
            let mut s = if denominator > 0.0 {
                ((b * f - c * e) / denominator).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    sqrt(((p1 + d1 * s) - (p2 + d2 * t)).norm_squared())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    #[test]
    fn point_to_segment() {
        let (a, b) = (v(0.0, 0.0, 0.0), v(2.0, 0.0, 0.0));
        assert_eq!(point_segment_distance(&v(1.0, 3.0, 4.0), &a, &b), 5.0);
        // Beyond an end: the distance to that end.
        assert_eq!(point_segment_distance(&v(5.0, 4.0, 0.0), &a, &b), 5.0);
        assert_eq!(point_segment_distance(&v(-3.0, 0.0, 4.0), &a, &b), 5.0);
        // A degenerate segment is a point.
        assert_eq!(point_segment_distance(&v(3.0, 4.0, 0.0), &a, &a), 5.0);
        let capsule = Capsule::new([0.0; 3], [2.0, 0.0, 0.0], 1.0);
        assert_eq!(capsule.signed_distance(&v(1.0, 0.5, 0.0)), -0.5);
        assert_eq!(capsule.signed_distance(&v(1.0, 0.0, 3.0)), 2.0);
    }

    #[test]
    fn segment_to_segment() {
        let o = v(0.0, 0.0, 0.0);
        // (Crossing segments: `segment_distances` below.) Parallel and overlapping.
        let d = segment_distance(&o, &v(2.0, 0.0, 0.0), &v(1.0, 3.0, 0.0), &v(4.0, 3.0, 0.0));
        assert!((d - 3.0).abs() < 1e-15);
        // Nearest points at ends, and degenerate segments.
        let d = segment_distance(&o, &v(1.0, 0.0, 0.0), &v(4.0, 4.0, 0.0), &v(5.0, 4.0, 0.0));
        assert!((d - 5.0).abs() < 1e-15);
        assert!(
            (segment_distance(&o, &o, &v(3.0, 4.0, 0.0), &v(3.0, 4.0, 0.0)) - 5.0).abs() < 1e-15
        );
    }

    #[test]
    fn segment_distances() {
        let v = |x: f64, y: f64, z: f64| Vector3::new(x, y, z);
        // Crossing at right angles, 1 apart.
        let d = segment_distance(
            &v(-1.0, 0.0, 0.0),
            &v(1.0, 0.0, 0.0),
            &v(0.0, -1.0, 1.0),
            &v(0.0, 1.0, 1.0),
        );
        assert!((d - 1.0).abs() < 1e-12);
        // Parallel and offset: the nearest ends.
        let d = segment_distance(
            &v(0.0, 0.0, 0.0),
            &v(1.0, 0.0, 0.0),
            &v(2.0, 1.0, 0.0),
            &v(3.0, 1.0, 0.0),
        );
        assert!((d - 2f64.sqrt()).abs() < 1e-12);
        // A point and a segment.
        let d = segment_distance(
            &v(0.5, 2.0, 0.0),
            &v(0.5, 2.0, 0.0),
            &v(0.0, 0.0, 0.0),
            &v(1.0, 0.0, 0.0),
        );
        assert!((d - 2.0).abs() < 1e-12);
    }
}
