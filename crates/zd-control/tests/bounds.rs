//! Bounds as constraints (docs/redundancy.md): under `MotionPolicy::Qp`
//! each step keeps the task first and the joints' position, velocity,
//! acceleration and jerk bounds as hard bounds of one small QP.

use std::sync::Arc;

use zd_control::path::{Circle, DesiredPath, StartRamp};
use zd_control::{
    run_closed_loop, ActuatorModel, Derivative, MotionLimits, MotionPolicy, Redundancy, RunOptions,
    RunSummary, SerialTracker, SimulatedActuator, TrackerConfig, Verdict,
};
use zd_kinematics::{samples, SerialChain, Task};

const VELOCITY: [f64; 7] = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61];
const ACCELERATION: [f64; 7] = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0];
const JERK: [f64; 7] = [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0];

fn panda() -> Arc<SerialChain> {
    Arc::new(samples::panda().unwrap())
}

fn qp(motion: bool) -> MotionLimits {
    let mut m = MotionLimits::none(7, MotionPolicy::Qp);
    if motion {
        (m.velocity, m.acceleration, m.jerk) = (VELOCITY.into(), ACCELERATION.into(), JERK.into());
    }
    m
}

struct Setup {
    task: Task,
    radius: f64,
    ramp: f64,
    redundancy: Redundancy,
    model: ActuatorModel,
    plant: SimulatedActuator,
}

impl Default for Setup {
    fn default() -> Self {
        Self {
            task: Task::Position,
            radius: 0.05,
            ramp: 0.0,
            redundancy: Redundancy::NONE,
            model: ActuatorModel::default(),
            plant: SimulatedActuator::default(),
        }
    }
}

fn run(name: &str, setup: &Setup, limits: Option<MotionLimits>, duration: f64) -> RunSummary {
    let config = TrackerConfig::new(name.parse().unwrap(), setup.task, 1e-3)
        .with_derivative(Derivative::Estimated)
        .with_redundancy(setup.redundancy)
        .with_model(setup.model.clone());
    let mut tracker = SerialTracker::new(panda(), config).unwrap();
    if let Some(l) = &limits {
        tracker = tracker.with_motion_limits(l).unwrap();
    }
    let start = tracker.tip_pose(&samples::PANDA_READY).unwrap().position;
    let circle = Circle::through(start, setup.radius, 4.0).unwrap();
    let path: Box<dyn DesiredPath> = if setup.ramp > 0.0 {
        Box::new(StartRamp::new(Box::new(circle), setup.ramp).unwrap())
    } else {
        Box::new(circle)
    };
    let options = RunOptions::new(duration).with_plant(setup.plant);
    run_closed_loop(&mut tracker, &*path, &samples::PANDA_READY, options).unwrap()
}

#[test]
fn the_drifting_arm_keeps_its_task_within_its_position_limits() {
    // No objective: the joints drift into panda_joint2's limit within
    // minutes. Clamped, ZD-III degrades (and fails later); as a constraint,
    // the other joints take over and the task holds.
    let clamped = run("ZD-III", &Setup::default(), None, 200.0);
    assert!(clamped.clamps > 1000 && clamped.verdict != Verdict::Tracked);
    let said = clamped.warnings.join("; ");
    assert!(
        said.contains("the run's first held joint \"panda_joint2\""),
        "{said}"
    );
    let kept = run("ZD-III", &Setup::default(), Some(qp(false)), 200.0);
    assert_eq!(
        (kept.verdict, kept.clamps, kept.broken_steps),
        (Verdict::Tracked, 0, 0)
    );
    assert!(kept.bound_steps > 1000 && kept.msste < 1e-7, "{kept:?}");
    assert!(
        kept.min_limit_distance.iter().all(|&d| d > -1e-12),
        "{kept:?}"
    );
}

#[test]
fn with_no_active_bound_the_step_is_the_unconstrained_laws_to_the_bit() {
    // The posture keeps the joints off their limits and the ramp keeps the
    // start within the motion limits: no bound is ever active.
    let setup = Setup {
        redundancy: Redundancy::default().with_posture(1.0),
        ramp: 0.5,
        ..Setup::default()
    };
    let plain = run("ZD-III", &setup, None, 20.0);
    let bounded = run("ZD-III", &setup, Some(qp(true)), 20.0);
    assert_eq!(bounded.bound_steps, 0);
    assert_eq!(plain.final_theta, bounded.final_theta);
    assert_eq!(plain.msste, bounded.msste);
}

#[test]
fn the_command_stream_meets_every_limit_through_a_servo() {
    // A first-order servo the law inverts, with the gain known: the
    // servo-inverting command is the one the QP bounds.
    let setup = Setup {
        task: Task::Pose,
        ramp: 0.5,
        model: ActuatorModel::default()
            .with_history(zd_control::HistorySource::Commanded)
            .with_servo_gain(0.1),
        plant: SimulatedActuator::default().with_servo_gain(0.1),
        ..Setup::default()
    };
    for name in ["NI", "ZD-III"] {
        let r = run(name, &setup, Some(qp(true)), 4.0);
        for (peaks, limits) in [
            (&r.peak_velocity, &VELOCITY),
            (&r.peak_acceleration, &ACCELERATION),
            (&r.peak_jerk, &JERK),
        ] {
            for (p, l) in peaks.iter().zip(limits.iter()) {
                assert!(*p <= l * (1.0 + 1e-6), "{name}: {peaks:?} vs {limits:?}");
            }
        }
        assert_eq!(r.verdict, Verdict::Tracked, "{name}: {r:?}");
    }
}

#[test]
fn a_task_the_bounds_cannot_meet_is_degraded_and_named() {
    // From rest, without a ramp, the jerk bounds cannot give the circle's
    // first steps: ZD-III's first commands are held, the run says which
    // bound held them, and nothing breaks a limit.
    let r = run("ZD-III", &Setup::default(), Some(qp(true)), 4.0);
    assert!(r.broken_steps > 0, "{r:?}");
    assert_ne!(r.verdict, Verdict::Tracked);
    let w = r.warnings.join("; ");
    assert!(
        w.contains("could not meet the task within the bounds")
            && w.contains("joint \"panda_joint"),
        "{w}"
    );
    assert!(w.contains("jerk") || w.contains("acceleration"), "{w}");
    // Within the limits to 10⁻⁶ (a third difference of commands near 1 rad
    // carries their rounding).
    for (p, l) in r.peak_jerk.iter().zip(JERK.iter()) {
        assert!(*p <= l * (1.0 + 1e-6), "{:?}", r.peak_jerk);
    }
    // A circle beyond the arm's reach within its limits: failed, the bound
    // named.
    let far = Setup {
        radius: 1.0,
        ..Setup::default()
    };
    let r = run("ZD-III", &far, Some(qp(false)), 4.0);
    assert_eq!(r.verdict, Verdict::Failed, "{:?}", r.warnings);
    assert!(
        r.warnings.join("; ").contains("position bound of joint"),
        "{:?}",
        r.warnings
    );
    assert!(
        r.min_limit_distance.iter().all(|&d| d >= -1e-12),
        // within rounding (the QP's solution snapped onto its boxes)
        "{:?}",
        r.min_limit_distance
    );
}

#[test]
fn a_margin_keeps_the_joints_inside_and_a_bad_one_is_named() {
    let mut m = qp(false);
    m.position_margin = 0.05;
    let r = run("ZD-III", &Setup::default(), Some(m.clone()), 200.0);
    assert!(
        r.min_limit_distance.iter().all(|&d| d >= 0.05 - 1e-12),
        "{r:?}"
    );
    assert_eq!(r.verdict, Verdict::Tracked);
    m.position_margin = 10.0;
    let config = TrackerConfig::new("ZD-III".parse().unwrap(), Task::Position, 1e-3);
    let e = SerialTracker::new(panda(), config)
        .unwrap()
        .with_motion_limits(&m)
        .unwrap_err();
    assert!(e.to_string().starts_with("position_margin: "), "{e}");
}

#[test]
fn a_velocity_bound_on_one_joint_is_taken_over_by_the_others() {
    // panda_joint7 held to 0.02 rad/s, below what the pose circle asks of
    // it: the bound is active on nearly every step, the other joints keep
    // the task, and the joint never moves faster.
    let mut limits = qp(false);
    limits.velocity[6] = 0.02;
    let setup = Setup {
        task: Task::Pose,
        redundancy: Redundancy::default().with_posture(1.0),
        ..Setup::default()
    };
    let r = run("ZD-III", &setup, Some(limits), 8.0);
    assert!(r.bound_steps > 7000, "{} bound steps", r.bound_steps);
    assert_eq!(
        (r.broken_steps, r.verdict),
        (0, Verdict::Tracked),
        "{:?}",
        r.warnings
    );
    assert!(
        r.peak_velocity[6] <= 0.02 * (1.0 + 1e-9),
        "{:?}",
        r.peak_velocity
    );
    assert!(r.msste < 1e-8, "{}", r.msste);
}

#[test]
fn a_locked_joint_under_qp_is_named_not_blamed_on_the_margin() {
    let urdf = r#"<robot name="locked">
  <link name="base"/><link name="a"/><link name="b"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="0.5" upper="0.5" velocity="1" effort="1"/></joint>
  <joint name="j3" type="revolute"><parent link="b"/><child link="tip"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
</robot>"#;
    let chain = SerialChain::from_urdf_str(urdf, &zd_kinematics::ChainSpec::new(None, Some("tip")))
        .unwrap();
    let config = TrackerConfig::new("ZD-III".parse().unwrap(), Task::Planar, 1e-3);
    let e = SerialTracker::new(chain, config)
        .unwrap()
        .with_motion_limits(&MotionLimits::none(3, MotionPolicy::Qp))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("joint \"j2\" is locked (lower = upper = 0.5)"),
        "{e}"
    );
    assert!(!e.contains("position_margin"), "{e}");
}
