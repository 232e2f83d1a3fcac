//! The base momentum monitor on MuJoCo's simulation (`validation/collision/drives`: clean, no
//! noise, the robot's true joint velocities, Coulomb and viscous friction in the joints). Its
//! sensor reads at each sample's instant, just after the drive torque (feed-forward, friction
//! compensation, PD) switched there. Fed those readings by the trapezoidal rule, the monitor
//! takes half of each switch's jump for the step before it; with the step's mean taken over its
//! own two ends instead (the reading just before the next switch is the one after it less the
//! jump the torque's known step gives), contact-free it stays within a few N and N*m, and
//! 100 N pushes are recovered as MuJoCo applied them.

use dh_dynamics::{
    BaseMomentumConfig, BaseMomentumMonitor, MomentumStatus, SensorSampling, Wrench,
};
use kuka_case_study::contact::TrueContact;
use kuka_case_study::data::{self, kuka_model, load_collision, Row, Sensor};
use kuka_case_study::{Robot, N};

/// The joints' friction as the dataset simulates it: -(fv qd + fc tanh(qd / smooth)), held over
/// each step at the velocity it starts from.
struct Friction {
    viscous: [f64; N],
    coulomb: [f64; N],
    smooth: f64,
}

impl Friction {
    fn of_dataset() -> Friction {
        let path = format!("{}/index.json", data::COLLISION_DRIVES);
        let index: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        let f = &index["friction"];
        let six = |key: &str| -> [f64; N] {
            std::array::from_fn(|i| f[key][i].as_f64().expect("six numbers"))
        };
        Friction {
            viscous: six("viscous_nm_s_per_rad"),
            coulomb: six("coulomb_nm"),
            smooth: f["smooth_rad_s"].as_f64().unwrap(),
        }
    }

    fn torque(&self, qd: &[f64; N]) -> [f64; N] {
        std::array::from_fn(|i| {
            -(self.viscous[i] * qd[i] + self.coulomb[i] * (qd[i] / self.smooth).tanh())
        })
    }
}

/// What the sensor's reading jumps by when the generalised force on the joints steps by
/// `step` at `q`: the base wrench's share of the acceleration's step, `M^-1 step`.
fn jump(q: &[f64; N], step: &[f64; N]) -> Wrench {
    let rest = [0.0; N];
    let (with, without) = (
        Robot::forward_dynamics(q, &rest, step),
        Robot::forward_dynamics(q, &rest, &rest),
    );
    let accel: [f64; N] = std::array::from_fn(|i| with[i] - without[i]);
    Robot::base_wrench(q, &rest, &accel) - Robot::gravity_wrench(q)
}

/// Each step's mean by the trapezoidal rule over its two ends: the reading after the switch at
/// its start, and the reading before the switch at its end (after it, less the jump).
fn step_means(rows: &[Row], friction: &Friction) -> Vec<Wrench> {
    let applied = |r: &Row| {
        let drive = r.drive.expect("the drives dataset");
        let f = friction.torque(&drive.qd);
        std::array::from_fn::<f64, N, _>(|i| drive.tau[i] + f[i])
    };
    let mut means = vec![rows[0].wrench];
    for k in 1..rows.len() {
        let (before, now) = (applied(&rows[k - 1]), applied(&rows[k]));
        let step: [f64; N] = std::array::from_fn(|i| now[i] - before[i]);
        let before_switch = rows[k].wrench - jump(&rows[k].q, &step);
        means.push((rows[k - 1].wrench + before_switch) * 0.5);
    }
    means
}

/// The monitor over a stretch of rows, with the true velocity (the drives' side of the
/// dataset) and `readings` as `sampling` says (the simulation has no bias).
fn observe(rows: &[Row], readings: &[Wrench], sampling: SensorSampling) -> Vec<MomentumStatus> {
    let config = BaseMomentumConfig {
        sampling,
        bias_time_constant: 0.0,
        ..BaseMomentumConfig::default()
    };
    let mut monitor = BaseMomentumMonitor::new(Robot, config).unwrap();
    let q = rows[0].q;
    monitor.tare([(&Robot::gravity_wrench(&q), &q)]).unwrap();
    // The logged times are float32 (2 us apart at 16 s): the samples are 1 ms apart.
    let start = rows[0].t;
    (rows.iter().zip(readings).enumerate())
        .map(|(k, (r, reading))| {
            let qd = r.drive.expect("the drives dataset").qd;
            let t = start + k as f64 * 1e-3;
            monitor.update(t, &r.q, &qd, reading).unwrap()
        })
        .collect()
}

/// The largest residual force and moment after the first 50 ms (the observer starts from rest
/// there while the robot moves).
fn largest(statuses: &[MomentumStatus]) -> (f64, f64) {
    (statuses[50..].iter()).fold((0.0f64, 0.0f64), |(f, m), s| {
        (
            f.max(s.residual.force.norm()),
            m.max(s.residual.moment.norm()),
        )
    })
}

#[test]
fn on_mujocos_simulation() {
    let data = load_collision(data::COLLISION_DRIVES, Sensor::Ideal).unwrap();
    let friction = Friction::of_dataset();
    let (mut means, mut instants) = ((0.0f64, 0.0f64), (0.0f64, 0.0f64));
    for cycle in &data.free {
        let readings: Vec<Wrench> = cycle.iter().map(|r| r.wrench).collect();
        let statuses = observe(
            cycle,
            &step_means(cycle, &friction),
            SensorSampling::PeriodMean,
        );
        assert!(statuses.iter().all(|s| s.event.is_none()), "a false alarm");
        let (f, m) = largest(&statuses);
        means = (means.0.max(f), means.1.max(m));
        let (f, m) = largest(&observe(cycle, &readings, SensorSampling::Instant));
        instants = (instants.0.max(f), instants.1.max(m));
    }
    let seconds: usize = data.free.iter().map(Vec::len).sum();
    println!(
        "contact-free, {:.0} s of MuJoCo: residual up to {:.2} N and {:.2} N*m with the steps' \
         means, {:.1} N and {:.1} N*m with the instantaneous readings",
        seconds as f64 * 1e-3,
        means.0,
        means.1,
        instants.0,
        instants.1
    );
    // Within a tenth of the collision monitor's exact-model thresholds (15 N, 18 N*m).
    assert!(means.0 < 1.5 && means.1 < 1.8, "{means:?}");
    // The half jumps are what instantaneous readings cost, many times that.
    assert!(instants.1 > 10.0 * means.1, "{instants:?}");

    // 100 N pushes (50 ms ramps, 150 ms holds): over the second half of the hold the residual's
    // force is MuJoCo's push in {S}, as the first-order filter follows it. The push is fixed
    // in its link's frame, so it turns with the link, and the filter lags it by its rate of
    // change over K; what is left of the ramp's lag (its slope over K, 40 N) decays as
    // exp(-K t) from the ramp's end.
    let model = kuka_model().unwrap();
    let gain = BaseMomentumConfig::default().gain;
    let (mut worst, mut worst_share) = (0.0f64, 0.0f64);
    let mut pushes = 0;
    for trial in data
        .trials
        .iter()
        .filter(|t| t.peak_n == 100.0 && !t.impact)
    {
        let statuses = observe(
            &trial.rows,
            &step_means(&trial.rows, &friction),
            SensorSampling::PeriodMean,
        );
        let push = |q: &[f64; N]| TrueContact::at(&model, q, trial).push.normalize() * 100.0;
        for (k, (row, status)) in trial.rows.iter().zip(&statuses).enumerate().skip(1) {
            let into = row.t - trial.onset;
            if !(0.125..=0.195).contains(&into) {
                continue;
            }
            let turning = (push(&row.q) - push(&trial.rows[k - 1].q)).norm() / 1e-3;
            let allowed = turning / gain + 40.0 * (-gain * (into - 0.05)).exp() + 0.5;
            let off = (status.residual.force - push(&row.q)).norm();
            assert!(
                off <= allowed,
                "{off} N > {allowed} N at {into} s into a push"
            );
            (worst, worst_share) = (worst.max(off), worst_share.max(off / allowed));
        }
        assert!(statuses.iter().any(|s| s.event.is_some()), "a push missed");
        pushes += 1;
    }
    println!(
        "{pushes} pushes of 100 N: the residual's force within {worst:.2} N of MuJoCo's, at most \
         {:.0} % of what the filter's lag allows",
        100.0 * worst_share
    );
    assert!(pushes >= 16, "{pushes}");
}

/// The dataset's own period means (`fx_mean..tz_mean`: Simpson's rule over each step's start,
/// middle and end in MuJoCo, `validation/collision_data.py`) are what a sensor that averages
/// over its period reads: they agree with the means rebuilt above from the instants' readings
/// (the trapezoidal rule, off by dt^2/12 times the wrench's second derivative), and the
/// monitor fed them stays as quiet contact-free as with those.
#[test]
fn the_datasets_period_means_are_the_steps_means() {
    let data = load_collision(data::COLLISION_DRIVES, Sensor::Ideal).unwrap();
    let friction = Friction::of_dataset();
    let (mut apart, mut quiet) = ((0.0f64, 0.0f64), (0.0f64, 0.0f64));
    for cycle in &data.free {
        let means: Vec<Wrench> = (cycle.iter())
            .map(|r| r.mean_wrench.expect("fx_mean..tz_mean"))
            .collect();
        for (rebuilt, mean) in step_means(cycle, &friction).iter().zip(&means).skip(1) {
            let off = *rebuilt - *mean;
            apart = (
                apart.0.max(off.force.norm()),
                apart.1.max(off.moment.norm()),
            );
        }
        let statuses = observe(cycle, &means, SensorSampling::PeriodMean);
        assert!(statuses.iter().all(|s| s.event.is_none()), "a false alarm");
        let (f, m) = largest(&statuses);
        quiet = (quiet.0.max(f), quiet.1.max(m));
    }
    println!(
        "period means against the rebuilt ones: up to {:.3} N, {:.3} N*m apart; the monitor on \
         them up to {:.2} N, {:.2} N*m contact-free",
        apart.0, apart.1, quiet.0, quiet.1
    );
    assert!(apart.0 < 1.0 && apart.1 < 1.0, "{apart:?}");
    assert!(quiet.0 < 1.5 && quiet.1 < 1.8, "{quiet:?}");
}
