//! What a Rust user meets on first adoption: no silent turns, no
//! non-rotations, the derivative mode the path calls for, shared models,
//! the tip's full pose, and readable values.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};
use zd_control::path::{Circle, DesiredPath, FixedOrientation, PathSample, Waypoints};
use zd_control::{
    run_closed_loop, Algorithm, ControlError, Derivative, RunOptions, SerialTracker, TrackerConfig,
};
use zd_kinematics::{samples, SerialChain, Task};

fn panda() -> Arc<SerialChain> {
    Arc::new(samples::panda().unwrap())
}

fn config(task: Task) -> TrackerConfig {
    TrackerConfig::default().with_task(task).with_tau(0.01)
}

#[test]
fn a_pose_task_on_a_bare_circle_holds_the_start_orientation() {
    let chain = panda();
    let q0 = samples::PANDA_READY;
    let mut probe = SerialTracker::new(Arc::clone(&chain), config(Task::Pose)).unwrap();
    let start = probe.tip_pose(&q0).unwrap();
    let circle = Circle::through(start.position, 0.05, 4.0).unwrap();
    let held = FixedOrientation {
        path: circle.clone(),
        rotation: start.rotation,
    };
    let options = RunOptions::new(4.0);
    let mut bare = SerialTracker::new(Arc::clone(&chain), config(Task::Pose)).unwrap();
    let a = run_closed_loop(&mut bare, &circle, &q0, options).unwrap();
    let mut fixed = SerialTracker::new(Arc::clone(&chain), config(Task::Pose)).unwrap();
    let b = run_closed_loop(&mut fixed, &held, &q0, options).unwrap();
    // The same run, to the bit: the bare circle holds R(θ0), not R = I.
    assert_eq!(a.final_theta, b.final_theta);
    assert!(a.msste_orientation < 1e-6, "{}", a.msste_orientation);
    let end = bare.tip_pose(&a.final_theta).unwrap();
    let turned = zd_control::tracker::rotation_log(&(end.rotation * start.rotation.transpose()));
    assert!(turned.norm() < 1e-6, "the tool turned by {}", turned.norm());
    // After a reset the hold is taken afresh, from the next first step.
    bare.reset();
    let q1 = [0.1, -0.2, 0.0, -2.0, 0.0, 1.9, 0.8];
    let mut next = [0.0; 7];
    bare.step(&circle.sample(0.0), &q1, &mut next).unwrap();
    let r1 = bare.tip_pose(&q1).unwrap().rotation;
    let (_, o) = bare.task_error(&q1, &circle.sample(0.0)).unwrap();
    assert!(o < 1e-12 && (r1 - end.rotation).norm() > 1e-3, "{o}");
}

#[test]
fn a_matrix_that_is_not_a_rotation_is_refused_by_name() {
    let mut t = SerialTracker::new(panda(), config(Task::Pose)).unwrap();
    let q0 = samples::PANDA_READY;
    let mut next = [0.0; 7];
    let p = t.tip_pose(&q0).unwrap().position;
    let base = PathSample::translational(p, Vector3::zeros());
    for (bad, det) in [
        (Matrix3::zeros(), "det R = 0.000000"),
        (
            Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0)),
            "det R = -1.000000",
        ),
        (Matrix3::identity() * 1.01, "det R = 1.030301"),
    ] {
        let e = t
            .step(
                &base.with_orientation(bad, Vector3::zeros()),
                &q0,
                &mut next,
            )
            .unwrap_err();
        assert!(matches!(
            e,
            ControlError::NotARotation {
                what: "desired rotation",
                ..
            }
        ));
        let text = e.to_string();
        assert!(
            text.starts_with("desired rotation is not a rotation"),
            "{text}"
        );
        assert!(text.contains(det), "{text}");
    }
    // A rotation rounded to f64 passes.
    let r = *nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 1.1).matrix();
    t.step(&base.with_orientation(r, Vector3::zeros()), &q0, &mut next)
        .unwrap();
}

/// One run of a waypoint path on the Panda's position task.
fn waypoint_run(config: TrackerConfig) -> Vec<f64> {
    let q0 = samples::PANDA_READY;
    let mut t = SerialTracker::new(panda(), config).unwrap();
    let p = t.tip_pose(&q0).unwrap().position;
    let times: Vec<f64> = (0..=20).map(|i| i as f64 * 0.25).collect();
    let points = times
        .iter()
        .map(|&s| p + 0.05 * Vector3::new(s.sin(), 1.0 - s.cos(), 0.0))
        .collect();
    let path = Waypoints::new(times, points).unwrap();
    assert!(!path.velocity_known() && !path.sample(1.0).velocity_known);
    run_closed_loop(&mut t, &path, &q0, RunOptions::new(5.0))
        .unwrap()
        .final_theta
}

#[test]
fn the_default_derivative_follows_the_path() {
    let c = config(Task::Position);
    assert_eq!(c.law.derivative, None);
    let default = waypoint_run(c.clone());
    let estimated = waypoint_run(c.clone().with_derivative(Derivative::Estimated));
    let known = waypoint_run(c.clone().with_derivative(Derivative::Known));
    assert_eq!(default, estimated, "a sampled path: estimated by default");
    assert_ne!(default, known);
    // An analytic path: known by default.
    let q0 = samples::PANDA_READY;
    let run = |c: TrackerConfig| {
        let mut t = SerialTracker::new(panda(), c).unwrap();
        let p = t.tip_pose(&q0).unwrap().position;
        let path = Circle::through(p, 0.05, 4.0).unwrap();
        run_closed_loop(&mut t, &path, &q0, RunOptions::new(2.0))
            .unwrap()
            .final_theta
    };
    assert_eq!(run(c.clone()), run(c.with_derivative(Derivative::Known)));
}

#[test]
fn one_model_serves_many_trackers() {
    let chain = panda();
    let trackers: Vec<SerialTracker> = ["NI", "ZD-I", "ZD-III"]
        .iter()
        .map(|a| {
            let c = config(Task::Position).with_algorithm(a.parse().unwrap());
            SerialTracker::new(Arc::clone(&chain), c).unwrap()
        })
        .collect();
    assert_eq!(Arc::strong_count(&chain), 4);
    assert!(trackers.iter().all(|t| Arc::ptr_eq(t.chain(), &chain)));
    // A chain by value still works (it moves into its own Arc).
    assert!(SerialTracker::new(samples::panda().unwrap(), config(Task::Position)).is_ok());
}

#[test]
fn the_tip_pose_carries_the_rotation() {
    let chain = panda();
    let q = [0.2, -0.4, 0.1, -2.1, 0.3, 1.7, 0.5];
    let mut t = SerialTracker::new(Arc::clone(&chain), config(Task::Pose)).unwrap();
    let pose = t.tip_pose(&q).unwrap();
    let mut d = chain.data();
    chain.forward_kinematics(&mut d, &q).unwrap();
    assert_eq!(pose.position, d.tip_position());
    assert_eq!(pose.rotation, *d.tip_rotation());
}

#[test]
fn values_read_and_print_as_a_user_expects() {
    let a: Algorithm = "zd-iii".parse().unwrap();
    assert_eq!(
        (a.to_string(), a.expected_order()),
        ("ZD-III".to_string(), 4)
    );
    assert_eq!("ni".parse::<Algorithm>().unwrap(), Algorithm::Newton);
    let chain = panda();
    let q0 = samples::PANDA_READY;
    let mut t = SerialTracker::new(chain, config(Task::Position)).unwrap();
    let p = t.tip_pose(&q0).unwrap().position;
    let path = Circle::through(p, 0.05, 4.0).unwrap();
    let r = run_closed_loop(&mut t, &path, &q0, RunOptions::new(4.0)).unwrap();
    let line = r.to_string();
    assert!(
        line.starts_with("ZD-III τ = 0.01 s, 400 updates: MSSTE ") && line.ends_with("tracked"),
        "{line}"
    );
    assert!(line.contains(&format!("{:.3e} m", r.msste)), "{line}");
}
