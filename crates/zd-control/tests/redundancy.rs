//! Secondary objectives in the task's null space (docs/redundancy.md): a
//! redundant arm that tracks for minutes without drifting into its limits,
//! at the formula's order; and DIK, the next-sample baseline.

use std::sync::Arc;

use zd_control::path::{Circle, DesiredPath};
use zd_control::{
    example1, run_closed_loop, Algorithm, Derivative, Redundancy, RunOptions, RunSummary,
    SerialTracker, TrackerConfig, Verdict,
};
use zd_kinematics::{SerialChain, Task};

const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

fn panda() -> Arc<SerialChain> {
    Arc::new(zd_kinematics::samples::panda().unwrap())
}

/// The 5 cm circle of period 4 s through the ready pose's tool centre point.
fn circle(tracker: &mut SerialTracker) -> Circle {
    let start = tracker.tip_pose(&READY).unwrap().position;
    Circle::through(start, 0.05, 4.0).unwrap()
}

fn panda_run(name: &str, task: Task, redundancy: Redundancy, duration: f64) -> RunSummary {
    let config = TrackerConfig::new(name.parse().unwrap(), task, 1e-3)
        .with_derivative(Derivative::Estimated)
        .with_redundancy(redundancy);
    let mut tracker = SerialTracker::new(panda(), config).unwrap();
    let path = circle(&mut tracker);
    run_closed_loop(&mut tracker, &path, &READY, RunOptions::new(duration)).unwrap()
}

#[test]
fn the_posture_keeps_the_panda_from_drifting_at_the_formulas_accuracy() {
    let posture = Redundancy::default().with_posture(1.0);
    for task in [Task::Position, Task::Pose] {
        let plain = panda_run("ZD-III", task, Redundancy::NONE, 40.0);
        let kept = panda_run("ZD-III", task, posture, 40.0);
        // Without it the joints wander by centiradians a cycle; with it they
        // come back every cycle, and the error stays at ZD-III's level.
        assert!(plain.cycle_drift.unwrap() > 1e-2, "{task:?} {plain:?}");
        assert!(kept.cycle_drift.unwrap() < 1e-9, "{task:?} {kept:?}");
        assert!(kept.msste < 1e-11, "{task:?} {}", kept.msste);
        assert_eq!((kept.clamps, kept.verdict), (0, Verdict::Tracked));
        assert_eq!(kept.min_limit_distance.len(), 7);
        assert!(kept.min_limit_distance.iter().all(|&d| d > 0.5));
    }
}

#[test]
fn the_posture_keeps_example1s_orders() {
    let posture = Redundancy::default().with_posture(1.0);
    let taus = [0.01, 0.005, 0.0025];
    for (name, order) in [("NI", 1.0), ("ZD-I", 2.0), ("ZD-II", 3.0), ("ZD-III", 4.0)] {
        let msste: Vec<f64> = taus
            .iter()
            .map(|&tau| {
                let config = example1::config(name.parse().unwrap(), Derivative::Known, tau)
                    .with_redundancy(posture);
                let mut tracker = SerialTracker::new(example1::chain(), config).unwrap();
                let r = run_closed_loop(
                    &mut tracker,
                    &example1::path(),
                    &example1::theta0(),
                    RunOptions::new(example1::DURATION),
                )
                .unwrap();
                assert!(r.cycle_drift.unwrap() < 1e-6, "{name} {tau}: {r:?}");
                r.msste
            })
            .collect();
        let slope = (msste[0] / msste[2]).ln() / (taus[0] / taus[2]).ln();
        assert!(
            (slope - order).abs() < 0.1,
            "{name}: slope {slope} ({msste:?})"
        );
    }
}

#[test]
fn a_given_posture_is_approached_in_the_null_space_and_a_reset_keeps_it() {
    let mut reference = READY;
    reference[0] += 0.2;
    reference[2] -= 0.2;
    let config = TrackerConfig::new("ZD-III".parse().unwrap(), Task::Position, 1e-3)
        .with_redundancy(Redundancy::default().with_posture(2.0));
    let mut tracker = SerialTracker::new(panda(), config.clone())
        .unwrap()
        .with_posture_reference(&reference)
        .unwrap();
    let path = circle(&mut tracker);
    let far = |q: &[f64]| {
        q.iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
    };
    let r = run_closed_loop(&mut tracker, &path, &READY, RunOptions::new(8.0)).unwrap();
    assert!(
        far(&r.final_theta) < 0.5 * far(&READY),
        "{:?}",
        r.final_theta
    );
    assert!(r.msste < 1e-10, "{}", r.msste);
    tracker.reset();
    let again = run_closed_loop(&mut tracker, &path, &READY, RunOptions::new(8.0)).unwrap();
    assert_eq!(again.final_theta, r.final_theta);
    // A reference needs a posture gain, and the chain's length.
    let plain = TrackerConfig::new("NI".parse().unwrap(), Task::Position, 1e-3);
    let e = SerialTracker::new(panda(), plain)
        .unwrap()
        .with_posture_reference(&reference)
        .unwrap_err();
    assert!(e.to_string().contains("posture"), "{e}");
    let e = SerialTracker::new(panda(), config)
        .unwrap()
        .with_posture_reference(&reference[..6])
        .unwrap_err();
    assert!(e.to_string().contains("posture"), "{e}");
}

/// A posture outside a joint's limits would pull that joint against its
/// limit for ever: refused, naming the joint and its limits. One at the
/// limit is a posture the arm can reach, and is taken.
#[test]
fn a_posture_outside_the_joint_limits_is_refused() {
    let config = TrackerConfig::new("ZD-III".parse().unwrap(), Task::Pose, 1e-3)
        .with_redundancy(Redundancy::default().with_posture(1.0));
    let mut outside = READY;
    outside[3] = 1.0; // panda_joint4 lies in [-3.0718, -0.0698]
    let e = SerialTracker::new(panda(), config.clone())
        .unwrap()
        .with_posture_reference(&outside)
        .unwrap_err();
    assert!(
        matches!(
            e,
            zd_control::ControlError::InvalidConfig {
                field: "posture",
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "posture: joint \"panda_joint4\" = 1 is outside its limits [-3.0718, -0.0698]: give a posture within every joint's limits"
    );
    let mut at_limit = READY;
    at_limit[3] = -0.0698;
    assert!(SerialTracker::new(panda(), config)
        .unwrap()
        .with_posture_reference(&at_limit)
        .is_ok());
}

#[test]
fn limit_avoidance_alone_keeps_the_drifting_arm_off_its_limits() {
    // Without objectives the position task drives panda_joint2 into its
    // limit within the first minutes; pushing away inside a margin of a
    // fifth of each range keeps every joint off its limits.
    let avoid = Redundancy::default().with_limit_avoidance(5.0, 0.2);
    let r = panda_run("ZD-III", Task::Position, avoid, 200.0);
    assert_eq!(r.clamps, 0, "{r:?}");
    assert!(r.min_limit_distance.iter().all(|&d| d > 0.0), "{r:?}");
    assert!(r.msste < 1e-10, "{}", r.msste);
    let plain = panda_run("ZD-III", Task::Position, Redundancy::NONE, 200.0);
    assert!(plain.clamps > 0 && plain.min_limit_distance.contains(&0.0));
}

#[test]
fn manipulability_moves_the_arm_away_from_its_singularity() {
    // Example 1's planar arm, started folded: climbing
    // log sqrt(det J J^T) in the null space doubles the manipulability
    // sqrt(det J J^T) the run ends at (2.5 to 4.9 here), and the task keeps
    // its accuracy.
    let theta0 = [0.1, 2.6, 0.1, 2.6, 0.1];
    let run = |redundancy: Redundancy| {
        let config = example1::config("ZD-III".parse().unwrap(), Derivative::Known, 0.001)
            .with_redundancy(redundancy);
        let mut tracker = SerialTracker::new(example1::chain(), config).unwrap();
        let start = tracker.tip_pose(&theta0).unwrap().position;
        let path = Circle::through(start, 0.05, 4.0).unwrap();
        let r = run_closed_loop(&mut tracker, &path, &theta0, RunOptions::new(8.0)).unwrap();
        let last = tracker.tip_pose(&r.final_theta).unwrap().position;
        (r, (last - path.sample(8.0).position).norm())
    };
    let (plain, _) = run(Redundancy::NONE);
    let (kept, err) = run(Redundancy::default().with_manipulability(5.0));
    assert!(err < 1e-9 && kept.msste < 1e-9, "{err} {}", kept.msste);
    let manipulability = |q: &[f64]| {
        let chain = example1::chain();
        let mut data = chain.data();
        chain.compute_jacobian(&mut data, q).unwrap();
        let j = data.jacobian_matrix();
        let jt = j.rows(0, 2).into_owned();
        (jt.clone() * jt.transpose()).determinant().sqrt()
    };
    assert!(
        manipulability(&kept.final_theta) > 1.5 * manipulability(&plain.final_theta),
        "{} vs {}",
        manipulability(&kept.final_theta),
        manipulability(&plain.final_theta)
    );
}

#[test]
fn dik_steps_toward_the_next_sample_at_order_two() {
    let dik: Algorithm = "DIK".parse().unwrap();
    assert_eq!((dik.name(), dik.expected_order()), ("DIK", 2));
    assert_eq!("next-sample".parse::<Algorithm>().unwrap(), dik);
    let tracker = SerialTracker::new(
        example1::chain(),
        example1::config(dik, Derivative::Known, 0.01),
    )
    .unwrap();
    assert_eq!(tracker.lead_steps(), 1);
    let taus = [0.01, 0.005, 0.0025];
    let msste: Vec<f64> = taus
        .iter()
        .map(|&tau| example1::run(dik, Derivative::Known, tau).unwrap().msste)
        .collect();
    let slope = (msste[0] / msste[2]).ln() / (taus[0] / taus[2]).ln();
    assert!((slope - 2.0).abs() < 0.1, "slope {slope} ({msste:?})");
    // Far below NI, which lags a sample; far above ZD-III.
    let ni = example1::run(Algorithm::Newton, Derivative::Known, 0.01)
        .unwrap()
        .msste;
    let zd3 = example1::run("ZD-III".parse().unwrap(), Derivative::Known, 0.01)
        .unwrap()
        .msste;
    assert!(
        msste[0] < ni / 100.0 && zd3 < msste[0] / 50.0,
        "{ni} {} {zd3}",
        msste[0]
    );
}

#[test]
fn manipulability_at_a_singular_start_is_held_to_the_joints_velocity_limits_and_named() {
    // Example 1's planar arm started all but stretched: the gradient of
    // log sqrt(det J J^T) grows without bound there. The objectives' step
    // is held to the joints' velocity limits (10 rad/s in the URDF), the
    // run says so naming the objective, and nothing spins away.
    let theta0 = [0.0, 1e-6, 0.0, 0.0, 0.0];
    let config = example1::config("ZD-III".parse().unwrap(), Derivative::Known, 0.001)
        .with_redundancy(Redundancy::default().with_manipulability(5.0));
    let mut tracker = SerialTracker::new(example1::chain(), config).unwrap();
    let start = tracker.tip_pose(&theta0).unwrap().position;
    let path = Circle::through(start - nalgebra::Vector3::new(0.05, 0.0, 0.0), 0.02, 4.0).unwrap();
    let r = run_closed_loop(&mut tracker, &path, &theta0, RunOptions::new(4.0)).unwrap();
    let said = r.warnings.join("; ");
    eprintln!(
        "{said}; peaks {:?}; drift {:?}",
        r.peak_velocity, r.cycle_drift
    );
    assert!(
        said.contains("null-space objectives (manipulability)"),
        "{said}"
    );
    assert!(tracker.stats().objective_capped_steps > 0);
    // The objectives' share within 10 rad/s, the task's and the
    // correction's beside it: 12.3 rad/s at most here (2.3e6 rad/s and a
    // drift of 2.6e3 rad before the cap).
    assert!(
        r.peak_velocity.iter().all(|v| *v <= 20.0),
        "{:?}",
        r.peak_velocity
    );
    assert!(r.cycle_drift.unwrap() < 1.0, "{:?}", r.cycle_drift);
    assert!(
        r.final_theta
            .iter()
            .all(|t| t.is_finite() && t.abs() < 100.0),
        "{:?}",
        r.final_theta
    );
}

/// The Panda with its left finger (a prismatic joint of 0 to 4 cm along
/// the hand's y axis) as the tip, as pybullet's and example-robot-data's
/// Pandas carry it: 8 joints.
fn panda_with_finger() -> Arc<SerialChain> {
    let text = zd_kinematics::samples::PANDA_URDF;
    let finger = r#"  <link name="panda_leftfinger"/>
  <joint name="panda_finger_joint1" type="prismatic">
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
</robot>"#;
    let text = text.replace("</robot>", finger);
    let spec = zd_kinematics::ChainSpec::new(Some("panda_link0"), Some("panda_leftfinger"));
    Arc::new(SerialChain::from_urdf_str(&text, &spec).unwrap())
}

#[test]
fn an_objective_never_breaks_a_chain_with_a_finger_at_its_limit() {
    // The finger's minimum-norm share drives it into its limit at 0: a
    // clamp after the law then breaks the task. With an objective on, the
    // joints' limits are the QP's constraints by default, and ZD-III
    // tracks, better than NI.
    let theta0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.0];
    let run = |name: &str, redundancy: Redundancy| {
        let config = TrackerConfig::new(name.parse().unwrap(), Task::Position, 1e-3)
            .with_derivative(Derivative::Known)
            .with_redundancy(redundancy);
        let mut t = SerialTracker::new(panda_with_finger(), config).unwrap();
        assert_eq!(t.default_bounds(), redundancy.is_active());
        let start = t.tip_pose(&theta0).unwrap().position;
        let path = Circle::through(start, 0.05, 4.0).unwrap();
        run_closed_loop(&mut t, &path, &theta0, RunOptions::new(8.0)).unwrap()
    };
    let posture = Redundancy::default().with_posture(1.0);
    let (zd3, ni) = (run("ZD-III", posture), run("NI", posture));
    eprintln!(
        "posture: ZD-III {:e} {}, NI {:e}",
        zd3.msste, zd3.verdict, ni.msste
    );
    assert_eq!(zd3.verdict, Verdict::Tracked, "{:?}", zd3.warnings);
    assert!(
        zd3.msste < 1e-7 && zd3.msste * 1e3 < ni.msste,
        "{} vs NI {}",
        zd3.msste,
        ni.msste
    );
    assert!(
        zd3.min_limit_distance.iter().all(|d| *d >= -1e-12),
        "{:?}",
        zd3.min_limit_distance
    );
    let plain = run("ZD-III", Redundancy::NONE);
    eprintln!("no objective: ZD-III {:e} {}", plain.msste, plain.verdict);
}
