//! The Stewart tracker: Example 2, time-varying orientation, leg limits, bad inputs.

use nalgebra::{Rotation3, Vector3};
use zd_control::path::{CylinderRose, DesiredPath, PathSample};
use zd_control::{
    example2, run_closed_loop, Algorithm, ControlError, Derivative, LimitPolicy, RunOptions,
    StewartConfig, StewartTracker,
};
use zd_core::convergence::loglog_slope;
use zd_core::{InputName, LimitViolation};
use zd_kinematics::stewart::{PlatformPose, StewartGeometry};

fn algo(name: &str) -> Algorithm {
    name.parse::<Algorithm>().unwrap()
}

/// The rose with the platform also turning: `R_d(t) = Rz(0.2 sin t)·Rx(0.1 sin 0.7t)`.
struct TurningRose(CylinderRose);

impl DesiredPath for TurningRose {
    fn sample(&self, t: f64) -> PathSample {
        let s = self.0.sample(t);
        let (a, b) = (0.2 * t.sin(), 0.1 * (0.7 * t).sin());
        let (da, db) = (0.2 * t.cos(), 0.07 * (0.7 * t).cos());
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), a);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), b);
        // ω = ȧ ẑ + Rz(a)·(ḃ x̂), in the base frame.
        s.with_orientation(
            *(rz * rx).matrix(),
            da * Vector3::z() + rz * (db * Vector3::x()),
        )
    }
    fn name(&self) -> &str {
        "turning-rose"
    }
}

fn run_turning(name: &str, derivative: Derivative, tau: f64) -> zd_control::RunSummary {
    let mut c = example2::config(algo(name), derivative, tau);
    c.law.derivative = Some(derivative);
    let mut t = StewartTracker::new(example2::geometry(), c, example2::pose0()).unwrap();
    let legs = t.legs_at(&example2::pose0()).unwrap();
    let opts = RunOptions {
        duration: 12.0,
        record_trace: false,
        tolerance: None,
        ..RunOptions::default()
    };
    run_closed_loop(&mut t, &TurningRose(example2::path()), &legs, opts).unwrap()
}

#[test]
fn time_varying_orientation_keeps_the_orders() {
    let taus = [0.01, 0.005, 0.0025];
    for (name, derivative) in [
        ("ZD-I", Derivative::Known),
        ("ZD-III", Derivative::Known),
        ("ZD-III", Derivative::Estimated),
    ] {
        let runs: Vec<_> = taus
            .iter()
            .map(|&tau| run_turning(name, derivative, tau))
            .collect();
        let pos: Vec<f64> = runs.iter().map(|r| r.msste).collect();
        let ori: Vec<f64> = runs.iter().map(|r| r.msste_orientation).collect();
        let expected = algo(name).expected_order() as f64;
        for (what, e) in [("position", &pos), ("orientation", &ori)] {
            let slope = loglog_slope(&taus, e, 1e-13).unwrap();
            assert!(
                (slope - expected).abs() < 0.2,
                "{name} {derivative:?} {what}: slope {slope}, {e:?}"
            );
        }
    }
}

#[test]
fn leg_limit_policies() {
    // Example 2 needs legs between about 1.0 and 1.2 m; cap them at 1.12 m.
    let geometry = StewartGeometry::default()
        .with_leg_limits(0.9, 1.12)
        .unwrap();
    let opts = RunOptions {
        duration: 10.0,
        record_trace: false,
        tolerance: None,
        ..RunOptions::default()
    };
    let run = |policy| {
        let mut c = example2::config(algo("ZD-II"), Derivative::Known, 0.01);
        c.law.limits = policy;
        let mut t = StewartTracker::new(geometry, c, example2::pose0()).unwrap();
        let legs = t.legs_at(&example2::pose0()).unwrap();
        run_closed_loop(&mut t, &example2::path(), &legs, opts)
    };
    let clamped = run(LimitPolicy::Clamp).unwrap();
    assert!(clamped.clamps > 0);
    assert!(clamped.final_theta.iter().all(|l| (0.9..=1.12).contains(l)));
    let ignored = run(LimitPolicy::Ignore).unwrap();
    assert_eq!(ignored.clamps, 0);
    let err = run(LimitPolicy::Error).unwrap_err();
    // The run names the step; the step names the leg.
    assert!(err.to_string().starts_with("step "), "{err}");
    match err {
        ControlError::AtStep { step, time, error } => {
            assert!(step > 0 && (time - step as f64 * 0.01).abs() < 1e-12);
            match *error {
                ControlError::Limit(LimitViolation {
                    input: InputName::Leg(leg),
                    lower,
                    upper,
                    value,
                    commanded: true,
                }) => {
                    assert!(
                        (1..=6).contains(&leg) && lower == 0.9 && upper == 1.12 && value > 1.12
                    );
                }
                other => panic!("{other}"),
            }
        }
        other => panic!("{other}"),
    }
}

#[test]
fn bad_inputs_leave_the_tracker_unchanged() {
    let c = example2::config(algo("ZD-III"), Derivative::Estimated, 0.01);
    let mut a = StewartTracker::new(example2::geometry(), c.clone(), example2::pose0()).unwrap();
    let mut b = a.clone();
    let path = example2::path();
    let mut la = a.legs_at(&example2::pose0()).unwrap();
    let mut lb = la;
    let (mut na, mut nb) = ([0.0; 6], [0.0; 6]);
    for k in 0..40 {
        let s = path.sample(k as f64 * 0.01);
        if k == 10 {
            let mut bad = la;
            bad[4] = f64::NAN;
            assert!(matches!(
                a.step(&s, &bad, &mut na),
                Err(ControlError::Input(zd_core::InputError::NotFinite { .. }))
            ));
            let far = [5.0, 0.1, 5.0, 0.1, 5.0, 0.1];
            assert!(
                a.step(&s, &far, &mut na).is_err(),
                "unreachable legs: FK fails, typed"
            );
            let mut nan_sample = s;
            if let Some(o) = &mut nan_sample.orientation {
                o.rotation[(1, 1)] = f64::NAN;
            }
            assert!(a.step(&nan_sample, &la, &mut na).is_err());
            assert!(a.step(&s, &la[..5], &mut na).is_err());
        }
        a.step(&s, &la, &mut na).unwrap();
        b.step(&s, &lb, &mut nb).unwrap();
        assert_eq!(na, nb, "step {k}");
        la = na;
        lb = nb;
    }
    assert!(StewartTracker::new(
        example2::geometry(),
        StewartConfig::new(algo("ZD-III"), -1.0),
        example2::pose0()
    )
    .is_err());
    let mut unstable = example2::config(algo("ZD-III"), Derivative::Known, 0.01);
    unstable.law.h = 0.5;
    let e = StewartTracker::new(example2::geometry(), unstable, example2::pose0()).unwrap_err();
    assert!(e.to_string().contains("stable range"), "{e}");
    let mut nan_pose = PlatformPose::home();
    nan_pose.position.x = f64::NAN;
    assert!(StewartTracker::new(example2::geometry(), c, nan_pose).is_err());
}

#[test]
fn sensor_pose_and_fk_pose_give_the_same_command() {
    let c = example2::config(algo("ZD-III"), Derivative::Known, 0.01);
    let mut a = StewartTracker::new(example2::geometry(), c, example2::pose0()).unwrap();
    let mut b = a.clone();
    let s = example2::path().sample(0.0);
    let legs = a.legs_at(&example2::pose0()).unwrap();
    let (mut na, mut nb) = ([0.0; 6], [0.0; 6]);
    a.step(&s, &legs, &mut na).unwrap();
    b.step_with_pose(&s, &legs, &example2::pose0(), &mut nb)
        .unwrap();
    for (x, y) in na.iter().zip(&nb) {
        assert!((x - y).abs() < 1e-12);
    }
}

#[test]
fn a_matrix_that_is_not_a_rotation_is_refused_at_every_entry() {
    use zd_control::{example2, Algorithm, ControlError, Derivative, StewartTracker};
    let bad = zd_kinematics::stewart::PlatformPose {
        position: example2::pose0().position,
        rotation: 2.0 * nalgebra::Matrix3::identity(),
    };
    let config = example2::config(
        "ZD-III".parse::<Algorithm>().unwrap(),
        Derivative::Known,
        1e-3,
    );
    let e = StewartTracker::new(example2::geometry(), config.clone(), bad).unwrap_err();
    assert!(matches!(e, ControlError::NotARotation { .. }), "{e}");
    let mut t = StewartTracker::new(example2::geometry(), config, example2::pose0()).unwrap();
    let e = t.legs_at(&bad).unwrap_err();
    assert!(e.to_string().contains("pose rotation"), "{e}");
}

/// The cycle drift is measured over the rose's closed lap (2π/ω), not over
/// one petal: over a petal every leg length changes by up to 0.15 m and the
/// drift read 0.152 m for every law; over the lap a ZD law's legs come back.
#[test]
fn example2_cycle_drift_is_over_the_closed_lap() {
    let path = example2::path();
    assert!((path.lap().unwrap() - path.lap_time()).abs() < 1e-12);
    for (name, tau, bound) in [("ZD-III", 0.001, 1e-5), ("ZD-I", 0.01, 1e-3)] {
        let mut t = StewartTracker::new(
            example2::geometry(),
            example2::config(algo(name), Derivative::Known, tau),
            example2::pose0(),
        )
        .unwrap();
        let legs = t.legs_at(&example2::pose0()).unwrap();
        let opts = RunOptions {
            duration: 2.0 * path.lap_time(),
            record_trace: false,
            tolerance: None,
            ..RunOptions::default()
        };
        let r = run_closed_loop(&mut t, &path, &legs, opts).unwrap();
        let drift = r.cycle_drift.unwrap();
        assert!(
            drift < bound,
            "{name} at tau = {tau}: cycle drift {drift:e}"
        );
    }
}
