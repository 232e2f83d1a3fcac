//! A capsule's surface as contact localisation needs it: where a line enters it, the surface
//! point nearest a line, and the surface as one sheet over which a contact point is searched.

use crate::Capsule;
use dh_core::math::{cos, sin, sin_cos, sqrt};
use nalgebra::Vector3;

/// Smallest s at which p + s u enters the capsule (u a unit vector), if it does.
pub(crate) fn entry(p: &Vector3<f64>, u: &Vector3<f64>, capsule: &Capsule) -> Option<f64> {
    let (a, b, r) = (capsule.from, capsule.to, capsule.radius);
    let d = b - a;
    let length2 = d.norm_squared();
    let mut best: Option<f64> = None;
    let mut consider = |s: f64| {
        if s.is_finite() && best.is_none_or(|b| s < b) {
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
            let s = (-qb - sqrt(disc)) / (2.0 * qa);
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
            let s = -half_b - sqrt(disc);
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
pub(crate) fn nearest(
    p: &Vector3<f64>,
    u: &Vector3<f64>,
    capsule: &Capsule,
) -> (Vector3<f64>, f64) {
    let (a, b, r) = (capsule.from, capsule.to, capsule.radius);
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

/// A capsule's surface as one sheet: arc length `s` from the tip of the `from` cap, over the
/// cylinder, to the tip of the `to` cap, and the angle `phi` about the axis.
pub(crate) struct Sheet {
    pub(crate) a: Vector3<f64>,
    pub(crate) b: Vector3<f64>,
    pub(crate) axis: Vector3<f64>,
    pub(crate) e1: Vector3<f64>,
    pub(crate) e2: Vector3<f64>,
    pub(crate) radius: f64,
    pub(crate) length: f64,
}

impl Sheet {
    pub(crate) fn new(capsule: &Capsule) -> Option<Sheet> {
        let (a, b, radius) = (capsule.from, capsule.to, capsule.radius);
        if !(radius.is_finite() && radius > 0.0 && a.iter().chain(b.iter()).all(|x| x.is_finite()))
        {
            return None;
        }
        let length = (b - a).norm();
        let axis = if length > 0.0 {
            (b - a) / length
        } else {
            Vector3::z()
        };
        let helper = if axis.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let e1 = axis.cross(&helper).normalize();
        let e2 = axis.cross(&e1);
        Some(Sheet {
            a,
            b,
            axis,
            e1,
            e2,
            radius,
            length,
        })
    }

    pub(crate) fn span(&self) -> f64 {
        core::f64::consts::PI * self.radius + self.length
    }

    /// The unit vector at angle `phi` about the axis.
    pub(crate) fn around(&self, phi: f64) -> Vector3<f64> {
        let (sin_phi, cos_phi) = sin_cos(phi);
        self.e1 * cos_phi + self.e2 * sin_phi
    }

    /// The surface point and outward normal at (s, phi).
    #[cfg(test)]
    pub(crate) fn at(&self, s: f64, phi: f64) -> (Vector3<f64>, Vector3<f64>) {
        self.at_around(s, self.around(phi))
    }

    pub(crate) fn at_around(&self, s: f64, around: Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let quarter = core::f64::consts::FRAC_PI_2 * self.radius;
        let s = s.clamp(0.0, self.span());
        let normal = if s < quarter {
            let theta = s / self.radius;
            -self.axis * cos(theta) + around * sin(theta)
        } else if s <= quarter + self.length {
            around
        } else {
            let theta = (s - quarter - self.length) / self.radius;
            self.axis * sin(theta) + around * cos(theta)
        };
        let centre = if s < quarter {
            self.a
        } else if s <= quarter + self.length {
            self.a + self.axis * (s - quarter)
        } else {
            self.b
        };
        (centre + normal * self.radius, normal)
    }

    #[cfg(test)]
    pub(crate) fn contains(&self, x: &Vector3<f64>) -> bool {
        let b = self.a + self.axis * self.length;
        dh_core::point_segment_distance(x, &self.a, &b) < self.radius * (1.0 - 1e-9)
    }
}
