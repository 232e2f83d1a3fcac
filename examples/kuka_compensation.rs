//! Prints the KUKA KR 1000 titan's base-sensor compensation at a few joint states.
//! Run with `cargo run --release --example kuka_compensation`.

dh_dynamics::dh_robot!("robots/kuka_kr1000.yaml");

/// A labelled joint state: q, qd, qdd.
type State = (&'static str, [f64; 6], [f64; 6], [f64; 6]);

fn main() {
    let deg = std::f64::consts::PI / 180.0;
    let states: [State; 4] = [
        ("at rest, zero pose", [0.0; 6], [0.0; 6], [0.0; 6]),
        (
            "at rest, arm turned",
            [30.0 * deg, -20.0 * deg, 45.0 * deg, 0.0, 30.0 * deg, 0.0],
            [0.0; 6],
            [0.0; 6],
        ),
        (
            "moving joints 1-3",
            [30.0 * deg, -20.0 * deg, 45.0 * deg, 0.0, 30.0 * deg, 0.0],
            [0.5, -0.3, 0.4, 0.0, 0.0, 0.0],
            [1.0, 0.5, -0.8, 0.0, 0.0, 0.0],
        ),
        (
            "moving all joints",
            [0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
            [0.3, 0.2, -0.1, 0.5, 0.4, 0.3],
            [0.2, -0.4, 0.6, -0.8, 1.0, -1.2],
        ),
    ];
    println!(
        "{} ({} DOF, {:.0} kg): wrench on the base sensor, in {{S}}",
        KukaKr1000Titan::NAME,
        KukaKr1000Titan::DOF,
        KukaKr1000Titan::TOTAL_MASS
    );
    for (label, q, qd, qdd) in states {
        let w = KukaKr1000Titan::base_wrench(&q, &qd, &qdd);
        let tau = KukaKr1000Titan::joint_torques(&q, &qd, &qdd);
        println!("\n{label}");
        println!(
            "  force  [N]   {:>12.3} {:>12.3} {:>12.3}",
            w.force[0], w.force[1], w.force[2]
        );
        println!(
            "  moment [N*m] {:>12.3} {:>12.3} {:>12.3}",
            w.moment[0], w.moment[1], w.moment[2]
        );
        println!(
            "  joint torques [N*m] {}",
            tau.map(|t| format!("{t:.1}")).join(" ")
        );
    }
}
