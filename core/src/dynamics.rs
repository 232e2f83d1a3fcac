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
