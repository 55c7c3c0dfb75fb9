//! Trackers on real arms: orders, task spaces, policies, bad inputs.

use nalgebra::{Matrix3, Vector3};
use zd_control::path::{Circle, DesiredPath, FixedOrientation, Line, PathSample};
use zd_control::{
    example1, run_closed_loop, Algorithm, ControlError, Derivative, LimitPolicy, RunOptions,
    SerialTracker, TrackerConfig,
};
use zd_core::{convergence::loglog_slope, CoreError, Formula};
use zd_core::{InputName, LimitViolation};
use zd_kinematics::{samples, ChainSpec, SerialChain, Task};

fn algo(name: &str) -> Algorithm {
    name.parse::<Algorithm>().unwrap()
}

fn run(
    chain: SerialChain,
    config: TrackerConfig,
    path: &dyn DesiredPath,
    theta0: &[f64],
    duration: f64,
) -> zd_control::RunSummary {
    let mut t = SerialTracker::new(chain, config).unwrap();
    run_closed_loop(
        &mut t,
        path,
        theta0,
        RunOptions {
            duration,
            record_trace: false,
            tolerance: None,
            ..RunOptions::default()
        },
    )
    .unwrap()
}

#[test]
fn example1_from_urdf_matches_example1_in_code() {
    let urdf = SerialChain::from_urdf_str(samples::PLANAR5_URDF, &ChainSpec::default()).unwrap();
    for name in ["NI", "ZD-III"] {
        let cfg = example1::config(algo(name), Derivative::Known, 0.01);
        let a = run(
            urdf.clone(),
            cfg,
            &example1::path(),
            &example1::theta0(),
            20.0,
        );
        let b = example1::run(algo(name), Derivative::Known, 0.01).unwrap();
        assert!(
            (a.msste - b.msste).abs() <= 1e-12 * b.msste.max(1e-9),
            "{name}: {} vs {}",
            a.msste,
            b.msste
        );
        assert_eq!(a.clamps, 0, "the ±π limits are never reached");
        assert_eq!(a.steps, 2000);
    }
}

#[test]
fn example1_orders_at_a_coarse_grid() {
    let taus = [0.01, 0.005, 0.0025];
    for (derivative, names) in [
        (Derivative::Known, &["NI", "ZD-I", "ZD-II", "ZD-III"][..]),
        (Derivative::Estimated, &["ZD-I", "ZD-II", "ZD-III"][..]),
    ] {
        for name in names {
            let a = algo(name);
            let errors: Vec<f64> = taus
                .iter()
                .map(|&t| example1::run(a, derivative, t).unwrap().msste)
                .collect();
            let slope = loglog_slope(&taus, &errors, 1e-13).unwrap();
            assert!(
                (slope - a.expected_order() as f64).abs() < 0.15,
                "{name} {derivative:?}: {slope} {errors:?}"
            );
        }
    }
}

#[test]
fn panda_pose_and_position_tasks_keep_their_orders() {
    let panda = samples::panda().unwrap();
    let q0 = samples::PANDA_READY;
    let mut probe = SerialTracker::new(
        panda.clone(),
        TrackerConfig::new(algo("NI"), Task::Pose, 0.01),
    )
    .unwrap();
    let start = probe.tip_pose(&q0).unwrap().position;
    let mut d = panda.data();
    panda.forward_kinematics(&mut d, &q0).unwrap();
    let rotation: Matrix3<f64> = *d.tip_rotation();
    let path = FixedOrientation {
        path: Circle::through(start, 0.05, 4.0).unwrap(),
        rotation,
    };
    let taus = [0.01, 0.005, 0.0025];
    for task in [Task::Position, Task::Pose] {
        for (name, derivative) in [
            ("ZD-I", Derivative::Known),
            ("ZD-III", Derivative::Known),
            ("ZD-III", Derivative::Estimated),
        ] {
            let errors: Vec<f64> = taus
                .iter()
                .map(|&tau| {
                    let mut c = TrackerConfig::new(algo(name), task, tau);
                    c.law.derivative = Some(derivative);
                    let r = run(panda.clone(), c, &path, &q0, 8.0);
                    assert_eq!(r.clamps, 0);
                    if task == Task::Pose {
                        assert!(
                            r.msste_orientation < 1e-3,
                            "orientation held: {}",
                            r.msste_orientation
                        );
                    }
                    r.msste
                })
                .collect();
            let slope = loglog_slope(&taus, &errors, 1e-13).unwrap();
            let expected = algo(name).expected_order() as f64;
            assert!(
                (slope - expected).abs() < 0.2,
                "{task:?} {name} {derivative:?}: slope {slope}, {errors:?}"
            );
        }
    }
}

#[test]
fn unstable_gain_is_refused_with_its_range() {
    let mut c = example1::config(algo("ZD-III"), Derivative::Known, 0.001);
    c.law.h = 0.3;
    let e = SerialTracker::new(example1::chain(), c.clone()).unwrap_err();
    assert!(matches!(
        e,
        ControlError::Core(CoreError::UnstableGain { .. })
    ));
    assert!(e.to_string().contains("(0, 0.280776)"), "{e}");
    c.law.h = 0.25;
    assert!(SerialTracker::new(example1::chain(), c.clone()).is_ok());
    c.law.tau = 0.0;
    assert!(matches!(
        SerialTracker::new(example1::chain(), c),
        Err(ControlError::InvalidConfig { field: "tau", .. })
    ));
}

#[test]
fn user_formulas_track_with_their_order() {
    // Taylor–Zhang typed in by hand: recognised, and the same numbers as ZD-II.
    let f = Formula::parse("1, -3/2, 1, -1/2").unwrap();
    assert_eq!(Algorithm::with_formula(f).name(), "ZD-II");
    let user = Algorithm::with_formula(f.with_name("typed-in").unwrap());
    assert_eq!(user.name(), "typed-in");
    assert_eq!(user.expected_order(), 3);
    let a = example1::run(user, Derivative::Known, 0.005).unwrap();
    let b = example1::run(algo("ZD-II"), Derivative::Known, 0.005).unwrap();
    assert!((a.msste - b.msste).abs() < 1e-15);
    // A 0-unstable formula needs the opt-in.
    let bad = Algorithm::with_formula(Formula::parse("1/3, 1/2, -1, 1/6").unwrap());
    assert!(SerialTracker::new(
        example1::chain(),
        example1::config(bad, Derivative::Known, 0.01)
    )
    .is_err());
}

#[test]
fn a_bad_sample_leaves_the_state_unchanged() {
    let cfg = example1::config(algo("ZD-III"), Derivative::Estimated, 0.01);
    let mut a = SerialTracker::new(example1::chain(), cfg.clone()).unwrap();
    let mut b = SerialTracker::new(example1::chain(), cfg).unwrap();
    let path = example1::path();
    let (mut ta, mut tb) = (example1::theta0(), example1::theta0());
    let (mut na, mut nb) = ([0.0; 5], [0.0; 5]);
    for k in 0..50 {
        let s = path.sample(k as f64 * 0.01);
        if k == 20 {
            let mut bad = s;
            bad.position.x = f64::NAN;
            let e = a.step(&bad, &ta, &mut na).unwrap_err();
            assert_eq!(e.to_string(), "desired position[0] is not finite");
            let mut theta_bad = ta;
            theta_bad[2] = f64::INFINITY;
            assert!(a.step(&s, &theta_bad, &mut na).is_err());
            assert!(a.step(&s, &ta[..4], &mut na).is_err());
        }
        a.step(&s, &ta, &mut na).unwrap();
        b.step(&s, &tb, &mut nb).unwrap();
        assert_eq!(na, nb, "step {k}");
        ta = na;
        tb = nb;
    }
}

/// A 2-link planar arm whose second joint is limited to [−0.5, 0.5].
fn limited_arm() -> SerialChain {
    let urdf = r#"<robot name="limited">
      <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
      <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/></joint>
      <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
        <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
      <joint name="t" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="1 0 0"/></joint>
    </robot>"#;
    SerialChain::from_urdf_str(urdf, &ChainSpec::default()).unwrap()
}

#[test]
fn joint_limit_policies() {
    // Ask the tip to come close to the base: j2 must bend past its limit.
    let start = Vector3::new(1.0 + 0.2f64.cos(), 0.2f64.sin(), 0.0);
    let path = Line::new(start, Vector3::new(0.6, 0.3, 0.0), 2.0).unwrap();
    let theta0 = [0.0, 0.2];
    let mut cfg = TrackerConfig::new(algo("ZD-I"), Task::Planar, 0.01);
    cfg.law.limits = LimitPolicy::Clamp;
    let clamped = run(limited_arm(), cfg.clone(), &path, &theta0, 3.0);
    assert!(clamped.clamps > 0);
    assert!(clamped.final_theta[1] <= 0.5 + 1e-15 && clamped.final_theta[1] >= -0.5 - 1e-15);
    cfg.law.limits = LimitPolicy::Ignore;
    let ignored = run(limited_arm(), cfg.clone(), &path, &theta0, 3.0);
    assert_eq!(ignored.clamps, 0);
    assert!(ignored.final_theta[1].abs() > 0.5);
    cfg.law.limits = LimitPolicy::Error;
    let mut t = SerialTracker::new(limited_arm(), cfg).unwrap();
    let e = run_closed_loop(
        &mut t,
        &path,
        &theta0,
        RunOptions {
            duration: 3.0,
            record_trace: false,
            tolerance: None,
            ..RunOptions::default()
        },
    )
    .unwrap_err();
    // The run names the step, the step names the joint.
    let ControlError::AtStep { step, error, .. } = e else {
        panic!("{e}")
    };
    assert!(step > 0);
    match *error {
        ControlError::Limit(LimitViolation {
            input: InputName::Joint(joint),
            lower,
            upper,
            commanded: true,
            ..
        }) => assert_eq!((joint.as_str(), lower, upper), ("j2", -0.5, 0.5)),
        other => panic!("{other}"),
    }
}

#[test]
fn a_path_out_of_reach_is_damped_and_stays_finite() {
    // The planar arm reaches 5 m; the path asks for 6 m at t = 5 s, is back
    // at the start at t = 10 s and stays there.
    let arm = example1::chain();
    let theta0 = [0.3, 0.2, 0.1, 0.1, 0.1];
    let mut probe = SerialTracker::new(
        arm.clone(),
        example1::config(algo("ZD-III"), Derivative::Known, 0.01),
    )
    .unwrap();
    let start = probe.tip_pose(&theta0).unwrap().position;
    struct OutAndBack(Vector3<f64>);
    impl DesiredPath for OutAndBack {
        fn sample(&self, t: f64) -> PathSample {
            let far = Vector3::new(6.0, 0.0, 0.0);
            if t >= 10.0 {
                return PathSample::translational(self.0, Vector3::zeros());
            }
            let w = std::f64::consts::PI / 10.0;
            let s = (w * t).sin().powi(2);
            let ds = w * (2.0 * w * t).sin();
            PathSample::translational(self.0 + s * (far - self.0), ds * (far - self.0))
        }
        fn name(&self) -> &str {
            "out-and-back"
        }
    }
    let path = OutAndBack(start);
    for name in ["NI", "ZD-I", "ZD-II", "ZD-III"] {
        let r = run(
            arm.clone(),
            example1::config(algo(name), Derivative::Known, 0.01),
            &path,
            &theta0,
            30.0,
        );
        assert!(r.damped_steps > 0, "{name}: damping engaged");
        assert!(
            r.max_error > 0.9,
            "{name}: the unreachable metre shows as error: {}",
            r.max_error
        );
        assert!(r.final_theta.iter().all(|v| v.is_finite()), "{name}");
        // Back in the workspace, the error comes back down.
        assert!(r.msste < 1e-6, "{name}: {}", r.msste);
    }
}

#[test]
fn wall_clock_mode_counts_misses() {
    let mut t = SerialTracker::new(
        example1::chain(),
        example1::config(algo("ZD-III"), Derivative::Known, 0.001),
    )
    .unwrap();
    let s =
        zd_control::run_wall_clock(&mut t, &example1::path(), &example1::theta0(), 0.2).unwrap();
    assert_eq!(s.steps, 200);
    assert!(s.deadline_misses <= s.steps);
    assert!(s.compute.median_ns > 0.0 && s.jitter.max_ns >= s.jitter.median_ns);
    assert!(s.max_error < 1e-3);
}

#[test]
fn a_task_with_more_rows_than_joints_is_refused_unless_opted_in() {
    let arm = SerialChain::planar(&[1.0; 2]).unwrap();
    for task in [Task::Position, Task::Pose] {
        let c = TrackerConfig::new(algo("ZD-III"), task, 0.01);
        let e = SerialTracker::new(arm.clone(), c).unwrap_err();
        assert_eq!(
            e,
            ControlError::Underactuated {
                task: task.name(),
                rows: task.dim(),
                joints: 2
            }
        );
        assert!(
            !e.to_string().contains("--"),
            "no CLI flag in a library error: {e}"
        );
    }
    // Planar on two joints is square; opted in, a position task runs in least squares.
    assert!(SerialTracker::new(
        arm.clone(),
        TrackerConfig::new(algo("NI"), Task::Planar, 0.01)
    )
    .is_ok());
    let mut c = TrackerConfig::new(algo("ZD-III"), Task::Position, 0.01);
    c.law.underactuated = true;
    let t = SerialTracker::new(arm, c).unwrap();
    let note = t.least_squares_note().unwrap();
    assert!(note.contains("3 rows but the chain has 2 joints"), "{note}");
}

/// An outside plant reuses the law: a point in the plane whose input is
/// its position (the input map is the identity) tracks a circle with
/// ZD-III's order.
#[test]
fn an_outside_plant_reuses_the_law() {
    use nalgebra::Vector3;
    use zd_control::{LawConfig, MapInfo, Measured, Plant, ZdTracker};
    use zd_kinematics::Task;

    struct Point {
        at: [f64; 2],
    }
    impl Plant for Point {
        fn input_dim(&self) -> usize {
            2
        }
        fn task(&self) -> Task {
            Task::Planar
        }
        fn limits(&self) -> Vec<(f64, f64)> {
            vec![(f64::NEG_INFINITY, f64::INFINITY); 2]
        }
        fn measure(&mut self, x: &[f64]) -> zd_control::Result<Measured> {
            self.at = [x[0], x[1]];
            self.pose_at(x)
        }
        fn pose_at(&mut self, x: &[f64]) -> zd_control::Result<Measured> {
            Ok(Measured {
                position: Vector3::new(x[0], x[1], 0.0),
                rotation: Matrix3::identity(),
            })
        }
        fn map(&mut self, u: &mut [f64], tau_xdot: &mut [f64]) -> zd_control::Result<MapInfo> {
            tau_xdot.copy_from_slice(u);
            Ok(MapInfo {
                damped: false,
                sigma_min: 1.0,
                objectives_capped: false,
            })
        }
    }
    let errors: Vec<f64> = [0.02, 0.01]
        .iter()
        .map(|&tau| {
            let config = LawConfig::new(algo("ZD-III"), tau, 0.1)
                .with_derivative(Derivative::Known)
                .with_limits(LimitPolicy::Ignore);
            let mut t = ZdTracker::with_plant(Point { at: [0.0; 2] }, config).unwrap();
            let path = Circle::new(Vector3::zeros(), 1.0, 5.0).unwrap();
            let r = run_closed_loop(
                &mut t,
                &path,
                &[1.0, 0.0],
                RunOptions {
                    duration: 10.0,
                    record_trace: false,
                    tolerance: None,
                    ..RunOptions::default()
                },
            )
            .unwrap();
            assert_eq!(r.verdict, zd_control::Verdict::Tracked);
            assert_eq!(t.plant().at.len(), 2);
            r.msste
        })
        .collect();
    let slope = (errors[0] / errors[1]).log2();
    assert!((slope - 4.0).abs() < 0.2, "{errors:?} slope {slope}");
}
