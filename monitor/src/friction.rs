//! Joint friction: viscous plus Coulomb per joint, the torque a drive spends on its joint's
//! friction, and its least-squares estimate from contact-free motion.
//!
//! The Coulomb part is `fc tanh(qd / smooth)`, a sign function smoothed over `smooth` rad/s
//! (m/s for prismatic joints), so that the model is continuous through rest, where a real
//! joint's stiction lies anyway between -fc and fc.

use dh_core::math::tanh;

/// Friction in each of `N` joints: the drive torque spent on it at joint velocity `qd` is
/// `viscous * qd + coulomb * tanh(qd / smooth)` (so `M qdd + h + friction(qd) = tau + tau_ext`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointFriction<const N: usize> {
    /// N*m*s/rad (N*s/m for prismatic joints), per joint.
    pub viscous: [f64; N],
    /// N*m (N), per joint.
    pub coulomb: [f64; N],
    /// The velocity over which the Coulomb part changes sign, > 0.
    pub smooth: f64,
}

/// Why friction could not be estimated or a friction model was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FrictionError {
    /// `smooth` or `window` not > 0, or a coefficient not finite.
    InvalidSetting(&'static str),
    /// An input was not finite.
    NonFinite,
    /// This joint never moved both ways fast enough to tell viscous from Coulomb friction.
    NotExcited { joint: usize },
}

impl core::fmt::Display for FrictionError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FrictionError::InvalidSetting(what) => write!(f, "invalid friction setting: {what}"),
            FrictionError::NonFinite => f.write_str("a friction input is not finite"),
            FrictionError::NotExcited { joint } => write!(
                f,
                "joint {} did not move enough to tell viscous from Coulomb friction",
                joint + 1
            ),
        }
    }
}

impl core::error::Error for FrictionError {}

impl<const N: usize> JointFriction<N> {
    /// No friction (the smoothing velocity 0.01 is irrelevant then).
    pub const NONE: Self = JointFriction {
        viscous: [0.0; N],
        coulomb: [0.0; N],
        smooth: 0.01,
    };

    /// A friction model, its coefficients finite and `smooth` > 0.
    pub fn new(viscous: [f64; N], coulomb: [f64; N], smooth: f64) -> Result<Self, FrictionError> {
        if !(smooth.is_finite() && smooth > 0.0) {
            return Err(FrictionError::InvalidSetting("smooth must be > 0"));
        }
        if !viscous.iter().chain(&coulomb).all(|v| v.is_finite()) {
            return Err(FrictionError::InvalidSetting(
                "every coefficient must be finite",
            ));
        }
        Ok(JointFriction {
            viscous,
            coulomb,
            smooth,
        })
    }

    /// The drive torque spent on friction at joint velocity `qd`.
    pub fn torque(&self, qd: &[f64; N]) -> [f64; N] {
        core::array::from_fn(|i| {
            self.viscous[i] * qd[i] + self.coulomb[i] * tanh(qd[i] / self.smooth)
        })
    }
}

/// Least squares of [`JointFriction`]'s two coefficients per joint from contact-free motion,
/// fed with what the drives spent beyond the rigid-body dynamics over each sample step (see
/// [`FrictionEstimator::add_step`]). Steps are summed over windows before they enter the fit:
/// the velocity noise in a step's momentum change cancels along a window, the friction does
/// not. No allocation.
#[derive(Clone, Debug)]
pub struct FrictionEstimator<const N: usize> {
    smooth: f64,
    window: u32,
    in_window: u32,
    sums: [[f64; 3]; N],
    /// Per joint: the normal equations' a11, a12, a22, b1, b2.
    normal: [[f64; 5]; N],
}

impl<const N: usize> FrictionEstimator<N> {
    /// An estimator for the Coulomb smoothing `smooth` that sums `window` steps per equation.
    pub fn new(smooth: f64, window: u32) -> Result<Self, FrictionError> {
        if !(smooth.is_finite() && smooth > 0.0) {
            return Err(FrictionError::InvalidSetting("smooth must be > 0"));
        }
        if window == 0 {
            return Err(FrictionError::InvalidSetting("window must be >= 1"));
        }
        Ok(FrictionEstimator {
            smooth,
            window,
            in_window: 0,
            sums: [[0.0; 3]; N],
            normal: [[0.0; 5]; N],
        })
    }

    /// One sample step of `dt` seconds from joint velocity `qd_before` to `qd_after`, over
    /// which the drives spent the impulse `spent` (N*m*s) beyond the rigid-body dynamics: the
    /// friction's impulse, integrated with the trapezoidal rule as the joint monitor does.
    /// A step with a non-finite input is refused and changes nothing.
    pub fn add_step(
        &mut self,
        spent: &[f64; N],
        qd_before: &[f64; N],
        qd_after: &[f64; N],
        dt: f64,
    ) -> Result<(), FrictionError> {
        let finite = |v: &[f64; N]| v.iter().all(|x| x.is_finite());
        if !(finite(spent) && finite(qd_before) && finite(qd_after) && dt.is_finite()) {
            return Err(FrictionError::NonFinite);
        }
        for i in 0..N {
            let s = &mut self.sums[i];
            s[0] += spent[i];
            s[1] += 0.5 * (qd_before[i] + qd_after[i]) * dt;
            s[2] += 0.5 * (tanh(qd_before[i] / self.smooth) + tanh(qd_after[i] / self.smooth)) * dt;
        }
        self.in_window += 1;
        if self.in_window == self.window {
            for (n, s) in self.normal.iter_mut().zip(&mut self.sums) {
                let [y, v, c] = *s;
                n[0] += v * v;
                n[1] += v * c;
                n[2] += c * c;
                n[3] += v * y;
                n[4] += c * y;
                *s = [0.0; 3];
            }
            self.in_window = 0;
        }
        Ok(())
    }

    /// The least-squares friction over the windows completed so far.
    pub fn estimate(&self) -> Result<JointFriction<N>, FrictionError> {
        let mut viscous = [0.0; N];
        let mut coulomb = [0.0; N];
        for (i, n) in self.normal.iter().enumerate() {
            let [a11, a12, a22, b1, b2] = *n;
            let det = a11 * a22 - a12 * a12;
            // Both regressors must vary independently: velocities of both signs and of more
            // than one size (relative test, so that units do not matter).
            if det.is_nan() || det <= 1e-9 * a11 * a22 {
                return Err(FrictionError::NotExcited { joint: i });
            }
            viscous[i] = (a22 * b1 - a12 * b2) / det;
            coulomb[i] = (a11 * b2 - a12 * b1) / det;
        }
        JointFriction::new(viscous, coulomb, self.smooth)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torque_is_viscous_plus_smoothed_coulomb() {
        let f = JointFriction::new([2.0, 0.5], [10.0, 1.0], 0.01).unwrap();
        let t = f.torque(&[1.0, -0.005]);
        assert!((t[0] - (2.0 + 10.0 * libm::tanh(100.0))).abs() < 1e-12);
        assert!((t[1] - (-0.0025 - libm::tanh(0.5))).abs() < 1e-12);
        assert_eq!(JointFriction::<2>::NONE.torque(&[3.0, -4.0]), [0.0, 0.0]);
        assert!(JointFriction::new([1.0], [1.0], 0.0).is_err());
        assert!(JointFriction::new([f64::NAN], [1.0], 0.1).is_err());
    }

    #[test]
    fn recovers_friction_from_exact_impulses() {
        let truth = JointFriction::new([40.0, 0.07], [61.0, 0.1], 0.01).unwrap();
        let mut e = FrictionEstimator::new(0.01, 50).unwrap();
        let dt = 1e-3;
        let velocity = |t: f64| [1.3 * (2.1 * t).sin(), 0.4 * (3.7 * t).cos()];
        for k in 0..20_000 {
            let (a, b) = (velocity(k as f64 * dt), velocity((k + 1) as f64 * dt));
            // The trapezoidal impulse of the true friction, as a drive log would give it.
            let (fa, fb) = (truth.torque(&a), truth.torque(&b));
            let spent = [0.5 * (fa[0] + fb[0]) * dt, 0.5 * (fa[1] + fb[1]) * dt];
            e.add_step(&spent, &a, &b, dt).unwrap();
        }
        let f = e.estimate().unwrap();
        for i in 0..2 {
            assert!((f.viscous[i] - truth.viscous[i]).abs() < 1e-9 * truth.viscous[i]);
            assert!((f.coulomb[i] - truth.coulomb[i]).abs() < 1e-9 * truth.coulomb[i]);
        }
        assert_eq!(
            e.add_step(&[f64::NAN, 0.0], &[0.0; 2], &[0.0; 2], dt),
            Err(FrictionError::NonFinite)
        );
    }

    #[test]
    fn a_joint_at_rest_is_not_excited() {
        let mut e = FrictionEstimator::<2>::new(0.01, 10).unwrap();
        for _ in 0..100 {
            e.add_step(&[1e-3, 0.0], &[1.0, 0.0], &[1.0, 0.0], 1e-3)
                .unwrap();
        }
        // Joint 1 moved at one velocity only: viscous and Coulomb are indistinguishable.
        assert_eq!(e.estimate(), Err(FrictionError::NotExcited { joint: 0 }));
    }
}
