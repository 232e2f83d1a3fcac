//! Built by `.ci/run`: if any dependency linked std, this crate's `#[panic_handler]` would
//! clash with std's (`duplicate lang item`), and the build would fail.

#![no_std]

use dh_dynamics::{
    fit_contact, fit_contact_with_joints, locate_contact, BaseMomentumConfig, BaseMomentumMonitor,
    CollisionMonitor, ImpulseHistory, JointImpulse, JointStatus, MomentumStatus, MonitorConfig,
    MonitorError, RobotDynamics, Status, Wrench,
};

dh_dynamics::dh_robot!("../../robots/kuka_kr1000.yaml", f32);

/// One control cycle of a controller that watches the KUKA: no allocation, no std.
pub fn watch(
    monitor: &mut CollisionMonitor<KukaKr1000Titan, 6>,
    t: f64,
    raw: &Wrench,
    q: &[f64; 6],
    qd: &[f64; 6],
    qdd: &[f64; 6],
) -> Result<Status, MonitorError> {
    monitor.update(t, raw, q, qd, qdd)
}

/// A monitor tared at `q` with the robot at rest.
pub fn tared_monitor(q: &[f64; 6]) -> Result<CollisionMonitor<KukaKr1000Titan, 6>, MonitorError> {
    let mut monitor = CollisionMonitor::new(KukaKr1000Titan, MonitorConfig::default())?;
    let rest = KukaKr1000Titan.gravity_wrench(q);
    monitor.tare([(&rest, q)])?;
    Ok(monitor)
}

/// One cycle of the base momentum monitor: encoder positions and velocities and the sensor's
/// mean over the period, no accelerations.
pub fn watch_momentum(
    monitor: &mut BaseMomentumMonitor<KukaKr1000Titan, 6>,
    t: f64,
    q: &[f64; 6],
    qd: &[f64; 6],
    mean: &Wrench,
) -> Result<MomentumStatus, MonitorError> {
    monitor.update(t, q, qd, mean)
}

/// A base momentum monitor tared at `q` with the robot at rest.
pub fn tared_momentum_monitor(
    q: &[f64; 6],
) -> Result<BaseMomentumMonitor<KukaKr1000Titan, 6>, MonitorError> {
    let mut monitor = BaseMomentumMonitor::new(KukaKr1000Titan, BaseMomentumConfig::default())?;
    let rest = KukaKr1000Titan.gravity_wrench(q);
    monitor.tare([(&rest, q)])?;
    Ok(monitor)
}

/// The robot's momentum in single precision.
pub fn momentum_f32(q: &[f32; 6], qd: &[f32; 6]) -> [f32; 6] {
    KukaKr1000Titan::base_momentum_f32(q, qd)
}

/// Where a contact wrench acts on the robot at `q`, both ways.
pub fn locate(wrench: &Wrench, q: &[f64; 6]) -> Option<(usize, usize)> {
    let capsules = KukaKr1000Titan::capsules(q);
    let line = locate_contact(wrench, &capsules, 10.0)?;
    let fit = fit_contact(wrench, &capsules, 10.0)?;
    Some((line.link, fit.link))
}

/// Where a contact acts, from the base impulse and the joints' impulse over the same samples
/// (recorded in `history`, no allocation).
pub fn locate_with_joints(
    impulse: &Wrench,
    history: &ImpulseHistory<6, 256>,
    (start, end): (f64, f64),
    q: &[f64; 6],
) -> Option<usize> {
    let joints = JointImpulse {
        axes: KukaKr1000Titan::joint_axes(q),
        impulse: history.between(start, end)?,
        weight: [0.02, 0.2, 0.25, 0.3, 2.3, 150.0],
    };
    let capsules = KukaKr1000Titan::capsules(q);
    fit_contact_with_joints(impulse, &joints, &capsules, &[true; 6], 1.0).map(|f| f.link)
}

/// Records a joint monitor's sample.
pub fn record(history: &mut ImpulseHistory<6, 256>, t: f64, status: &JointStatus<6>) {
    history.push(t, status);
}

/// The base wrench and joint torques in single precision, for an f32 FPU.
pub fn one_pass_f32(q: &[f32; 6], qd: &[f32; 6], qdd: &[f32; 6]) -> ([f32; 6], [f32; 6]) {
    KukaKr1000Titan::base_wrench_and_joint_torques_f32(q, qd, qdd)
}

/// What the robot carries, validated without std.
pub fn payload() -> Result<dh_dynamics::Payload, dh_dynamics::PayloadError> {
    dh_dynamics::Payload::new(
        1000.0,
        [0.0, 0.0, 0.3],
        [130.0, 130.0, 160.0, 0.0, 0.0, 0.0],
    )
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
