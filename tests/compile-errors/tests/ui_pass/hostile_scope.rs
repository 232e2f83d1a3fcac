// Ordinary user code next to the call must not change what the generated code means.
#![allow(non_camel_case_types, dead_code)]

enum Choice {
    Some,
    None,
}
use Choice::*;
type Option<T> = Result<T, ()>;
type f64 = f32;
type usize = u8;
type str = [u8];
struct Lanes;
fn sin_cos(_: f32) {}
fn sin_cos_array() {}
fn avx2() -> bool {
    false
}
fn fastest() {}
fn fastest_lanes() {}
trait Compiled {}
struct __F;
trait Fusion {}
struct Unfused;
struct Fused;
mod unfused {}
fn mul_add() {}
fn mul_add_constant() {}
fn splat() {}
// A method of every type under the names generated code calls.
trait Everywhere {
    fn mul_add(&self) {}
    fn mul_add_constant(&self) {}
    fn fused_mul_add(&self) {}
}
impl<T> Everywhere for T {}
struct JointAxis;
struct Capsule;
mod core {}

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml", f32, batch);

fn main() {
    let w = KukaKr1000Titan::base_wrench(&[0.1; 6], &[0.2; 6], &[0.3; 6]);
    let caps = KukaKr1000Titan::capsules(&[0.0; 6]);
    let axes = KukaKr1000Titan::joint_axes(&[0.0; 6]);
    assert!(w.force.z < 0.0 && caps[0].is_some() && axes[0].revolute);
    let _ = (JointAxis, Capsule);
    let _: Option<u8> = Ok(1);
    let _ = (Some, None, sin_cos(1.0), sin_cos_array(), avx2(), Lanes);
    let _ = (fastest(), fastest_lanes(), mul_add(), mul_add_constant(), splat());
    let _ = (__F, Unfused, Fused, 1.0f64.fused_mul_add());
    let (w32, _) =
        KukaKr1000Titan::base_wrench_and_joint_torques_f32(&[0.1; 6], &[0.2; 6], &[0.3; 6]);
    let lanes = [dh_dynamics::Lanes::<4>::splat(0.1); 6];
    let (w4, _) = KukaKr1000Titan::base_wrench_and_joint_torques_batch(&lanes, &lanes, &lanes);
    let wide = [dh_dynamics::Lanes::<8>::splat(0.1); 6];
    let (w8, _) = KukaKr1000Titan::base_wrench_and_joint_torques_batch(&wide, &wide, &wide);
    let m = dh_dynamics::RobotDynamics::mass_matrix(&KukaKr1000Titan, &[0.1; 6]);
    assert!(w32[2] < 0.0 && w4[2].0[3] < 0.0 && w8[2].0[7] < 0.0 && m[0][0] > 0.0);
}
