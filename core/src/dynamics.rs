//! The trait that every robot model implements: the types `dh_robot!` generates (unit structs,
//! so `&self` costs nothing) and runtime models loaded from a file or identified. Its functions
//! are the rows of the [API table](crate::api); this file only says how a row becomes a method.

use crate::Payload;

/// The payload's share of the base wrench, linear in its ten parameters: `Y * p` with `p =`
/// [`Payload::parameters`] is what the payload adds to [`RobotDynamics::base_wrench`]. Rows are
/// `[fx, fy, fz, mx, my, mz]` in {S}.
pub type PayloadRegressor = nalgebra::SMatrix<f64, 6, 10>;

/// The Rust type of an output shape of the API table, for `N` joints.
#[doc(hidden)]
#[macro_export]
macro_rules! __api_output_type {
    ([Wrench], $n:ident) => { $crate::Wrench };
    ([Momentum], $n:ident) => { $crate::Momentum };
    ([JointVector $label:ident], $n:ident) => { [f64; $n] };
    ([WrenchAndTorques], $n:ident) => { ($crate::Wrench, [f64; $n]) };
    ([JointMatrix $label:ident], $n:ident) => { [[f64; $n]; $n] };
    ([PayloadRegressor], $n:ident) => { $crate::PayloadRegressor };
    ([Capsules], $n:ident) => { [Option<$crate::Capsule>; $n] };
    ([JointAxes], $n:ident) => { [$crate::JointAxis; $n] };
    ([Poses], $n:ident) => { [$crate::Pose; $n] };
    ([Pose], $n:ident) => { $crate::Pose };
    ([Jacobian], $n:ident) => { [[f64; $n]; 6] };
    ([LinearAngular], $n:ident) => { [f64; 6] };
}

/// The trait and its `&R` impl, from the API table's rows.
macro_rules! robot_dynamics_trait {
    ($({
        name: $name:ident,
        with_payload: $with_payload:tt,
        inputs: $inputs:tt,
        output: $output:tt,
        kind: $kind:ident,
        variants: $variants:tt,
        default: $default:tt,
        doc: $doc:literal,
    })*) => {
        /// Rigid-body dynamics of a serial robot with `N` joints, for base-sensor compensation.
        ///
        /// Units are SI: joint positions in rad (m for prismatic joints), velocities and
        /// accelerations per second and per second squared; wrenches in {S}, the sensor frame,
        /// with the moment about its origin.
        pub trait RobotDynamics<const N: usize> {
            /// `name` in the robot file.
            fn name(&self) -> &str;
            /// Joint names from the base to the flange.
            fn joint_names(&self) -> [&str; N];
            /// Mass of all links, the base link included, kg.
            fn total_mass(&self) -> f64;
            $(
                robot_dynamics_trait!(@declare $name $inputs $output $default $doc);
                robot_dynamics_trait!(@declare_payload $with_payload $name $inputs $output $default);
            )*

            /// The Jacobian of a point fixed to a link, at joint positions `q`: rows 0-2 the
            /// point's linear velocity, rows 3-5 the link's angular velocity, both in {S}, per
            /// unit of each joint's velocity, so that `v = J qd`. `link` counts as the arrays
            /// of [`forward_kinematics`](Self::forward_kinematics) and `capsules` do (0 for the
            /// link the first joint moves, frame {1}); `point` is given in that link's frame,
            /// m. Joints after the link move it not, and their columns are zero. `None` when
            /// `link` is not below `N`.
            ///
            /// What contact localisation needs at a contact point; at the flange it is
            /// [`flange_jacobian`](Self::flange_jacobian). Built from `forward_kinematics` and
            /// `joint_axes`: column j is [`JointAxis::lever`](crate::JointAxis::lever) at the
            /// point, then the axis's direction for a revolute joint (zero for a prismatic one).
            fn jacobian_at(
                &self,
                q: &[f64; N],
                link: usize,
                point: &[f64; 3],
            ) -> Option<[[f64; N]; 6]> {
                let frame = self.forward_kinematics(q).get(link).copied()?;
                let at = frame.act(&nalgebra::Vector3::from(*point));
                let axes = self.joint_axes(q);
                let mut jacobian = [[0.0; N]; 6];
                for (j, axis) in axes.iter().enumerate().take(link + 1) {
                    let linear = axis.lever(&at);
                    let angular = match axis.revolute {
                        true => axis.direction,
                        false => nalgebra::Vector3::zeros(),
                    };
                    for k in 0..3 {
                        jacobian[k][j] = linear[k];
                        jacobian[3 + k][j] = angular[k];
                    }
                }
                Some(jacobian)
            }
        }

        impl<R: RobotDynamics<N> + ?Sized, const N: usize> RobotDynamics<N> for &R {
            fn name(&self) -> &str {
                (**self).name()
            }
            fn joint_names(&self) -> [&str; N] {
                (**self).joint_names()
            }
            fn total_mass(&self) -> f64 {
                (**self).total_mass()
            }
            $(
                robot_dynamics_trait!(@forward $name $inputs $output);
                robot_dynamics_trait!(@forward_payload $with_payload $inputs $output);
            )*
            #[inline]
            fn jacobian_at(
                &self,
                q: &[f64; N],
                link: usize,
                point: &[f64; 3],
            ) -> Option<[[f64; N]; 6]> {
                (**self).jacobian_at(q, link, point)
            }
        }
    };
    (@declare $name:ident [$($input:ident),*] $output:tt [] $doc:literal) => {
        #[doc = concat!($doc, ".")]
        fn $name(&self, $($input: &[f64; N]),*) -> $crate::__api_output_type!($output, N);
    };
    (@declare $name:ident [$($input:ident),*] $output:tt [$default:ident] $doc:literal) => {
        #[doc = concat!($doc, ".")]
        fn $name(&self, $($input: &[f64; N]),*) -> $crate::__api_output_type!($output, N) {
            $crate::api::defaults::$default(self, None, $($input),*)
        }
    };
    (@declare_payload [] $($rest:tt)*) => {};
    (@declare_payload [$with_payload:ident] $name:ident [$($input:ident),*] $output:tt []) => {
        #[doc = concat!("[`", stringify!($name), "`](Self::", stringify!($name), ") with `payload` fixed to the last link.")]
        fn $with_payload(
            &self,
            $($input: &[f64; N],)*
            payload: &Payload,
        ) -> $crate::__api_output_type!($output, N);
    };
    (@declare_payload [$with_payload:ident] $name:ident [$($input:ident),*] $output:tt [$default:ident]) => {
        #[doc = concat!("[`", stringify!($name), "`](Self::", stringify!($name), ") with `payload` fixed to the last link.")]
        fn $with_payload(
            &self,
            $($input: &[f64; N],)*
            payload: &Payload,
        ) -> $crate::__api_output_type!($output, N) {
            $crate::api::defaults::$default(self, Some(payload), $($input),*)
        }
    };
    (@forward $name:ident [$($input:ident),*] $output:tt) => {
        #[inline]
        fn $name(&self, $($input: &[f64; N]),*) -> $crate::__api_output_type!($output, N) {
            (**self).$name($($input),*)
        }
    };
    (@forward_payload [] $($rest:tt)*) => {};
    (@forward_payload [$with_payload:ident] [$($input:ident),*] $output:tt) => {
        #[inline]
        fn $with_payload(
            &self,
            $($input: &[f64; N],)*
            payload: &Payload,
        ) -> $crate::__api_output_type!($output, N) {
            (**self).$with_payload($($input,)* payload)
        }
    };
}

crate::robot_api!(robot_dynamics_trait);
