//! Motion through singular configurations: a path through the base of a
//! two-link arm (folded, rank 1), a path out to full stretch and back, and
//! the gain report a run summary carries; near a singularity, the exact step
//! when the joints can take it.

use nalgebra::Vector3;
use zd_control::path::{Circle, DesiredPath, Line, PathSample};
use zd_control::{
    run_closed_loop, Algorithm, Derivative, Redundancy, RunOptions, RunSummary, SerialTracker,
    TrackerConfig, Verdict,
};
use zd_core::{Formula, StabilityPolicy};
use zd_kinematics::{SerialChain, Task};

/// Two unit links; elbow-up joint angles putting the tip at `(x, y)`.
fn two_link_ik(x: f64, y: f64) -> [f64; 2] {
    let c2 = (x * x + y * y - 2.0) / 2.0;
    let q2 = c2.clamp(-1.0, 1.0).acos();
    [y.atan2(x) - q2.sin().atan2(1.0 + q2.cos()), q2]
}

fn run(name: &str, path: &dyn DesiredPath, theta0: &[f64], duration: f64) -> RunSummary {
    let arm = SerialChain::planar(&[1.0, 1.0]).unwrap();
    let mut cfg = TrackerConfig::new(name.parse::<Algorithm>().unwrap(), Task::Planar, 0.01);
    cfg.law.derivative = Some(Derivative::Known);
    let mut t = SerialTracker::new(arm, cfg).unwrap();
    run_closed_loop(
        &mut t,
        path,
        theta0,
        RunOptions {
            duration,
            record_trace: true,
            tolerance: None,
            ..RunOptions::default()
        },
    )
    .unwrap()
}

/// Largest error over the samples at or after `t`.
fn max_error_after(r: &RunSummary, t: f64) -> f64 {
    let trace = r.trace.as_ref().unwrap();
    trace
        .times
        .iter()
        .zip(&trace.errors)
        .filter(|(s, _)| **s >= t)
        .fold(0.0, |m, (_, e)| m.max(*e))
}

#[test]
fn a_path_through_the_base_is_damped_and_recovers() {
    // From (0.5, 0) through the base (0, 0), where the folded arm's Jacobian
    // has rank 1 and the first column vanishes, to (−0.5, 0) in 4 s; held.
    let path = Line::new(
        Vector3::new(0.5, 0.0, 0.0),
        Vector3::new(-0.5, 0.0, 0.0),
        4.0,
    )
    .unwrap();
    let theta0 = two_link_ik(0.5, 0.0);
    for name in ["NI", "ZD-I", "ZD-II", "ZD-III"] {
        let r = run(name, &path, &theta0, 20.0);
        let trace = r.trace.as_ref().unwrap();
        assert!(
            trace.thetas.iter().all(|v| v.is_finite()),
            "{name}: finite joints"
        );
        assert!(r.damped_steps > 0, "{name}: damping engaged");
        assert!(
            r.min_sigma < 0.05,
            "{name}: the singularity was met ({})",
            r.min_sigma
        );
        // The error stays bounded through the singularity ...
        assert!(r.max_error < 0.05, "{name}: {}", r.max_error);
        // ... that comes back down once the path is regular and held.
        let late = max_error_after(&r, 12.0);
        assert!(late < 1e-6, "{name}: error after the singularity {late}");
        println!(
            "through the base, {name}: damped {} of {} steps, min sigma {:.2e}, max error {:.3e} m, after 12 s {:.1e} m",
            r.damped_steps, r.steps, r.min_sigma, r.max_error, late
        );
    }
}

#[test]
fn a_path_to_full_stretch_and_back_stays_finite() {
    // Out along x to the boundary of the workspace (2 m, the arm straight,
    // rank 1) and back to 1.5 m.
    struct ToStretch;
    impl DesiredPath for ToStretch {
        fn sample(&self, t: f64) -> PathSample {
            let w = std::f64::consts::PI / 8.0;
            let (s, ds) = if t < 8.0 {
                ((w * t).sin().powi(2), w * (2.0 * w * t).sin())
            } else {
                (0.0, 0.0)
            };
            PathSample::translational(
                Vector3::new(1.5 + 0.5 * s, 0.0, 0.0),
                Vector3::new(0.5 * ds, 0.0, 0.0),
            )
        }
        fn name(&self) -> &str {
            "to-full-stretch"
        }
    }
    let theta0 = two_link_ik(1.5, 0.0);
    for name in ["NI", "ZD-I", "ZD-II", "ZD-III"] {
        let r = run(name, &ToStretch, &theta0, 24.0);
        let trace = r.trace.as_ref().unwrap();
        assert!(trace.thetas.iter().all(|v| v.is_finite()), "{name}");
        assert!(
            r.damped_steps > 0,
            "{name}: damping engaged near full stretch"
        );
        assert!(r.max_error < 0.1, "{name}: {}", r.max_error);
        let late = max_error_after(&r, 16.0);
        assert!(late < 1e-6, "{name}: error after returning {late}");
        println!(
            "to full stretch, {name}: damped {} of {} steps, min sigma {:.2e}, max error {:.3e} m, after 16 s {:.1e} m",
            r.damped_steps, r.steps, r.min_sigma, r.max_error, late
        );
    }
}

#[test]
fn the_run_summary_flags_an_edge_gain_and_a_zero_unstable_formula() {
    let path = Line::new(
        Vector3::new(1.2, 0.3, 0.0),
        Vector3::new(0.9, 0.6, 0.0),
        1.0,
    )
    .unwrap();
    let theta0 = two_link_ik(1.2, 0.3);
    let arm = SerialChain::planar(&[1.0, 1.0]).unwrap();
    let opts = RunOptions {
        duration: 2.0,
        record_trace: false,
        tolerance: None,
        ..RunOptions::default()
    };
    let summary = |cfg: TrackerConfig| {
        let mut t = SerialTracker::new(arm.clone(), cfg).unwrap();
        run_closed_loop(&mut t, &path, &theta0, opts).unwrap()
    };
    let zd3 = "ZD-III".parse::<Algorithm>().unwrap();
    // ZD-III is stable for h ∈ (0, (√17 − 3)/4 ≈ 0.2808).
    let mut cfg = TrackerConfig::new(zd3, Task::Planar, 0.01);
    let calm = summary(cfg.clone()).gain;
    assert!(!calm.edge_of_range && !calm.zero_unstable && calm.cautions().is_empty());
    let zd_core::GainInterval { lo, hi } = calm.stable_range.unwrap();
    assert!(lo == 0.0 && (hi - (17f64.sqrt() - 3.0) / 4.0).abs() < 1e-9);
    cfg.law.h = 0.27;
    let edge = summary(cfg).gain;
    assert!(edge.edge_of_range && edge.spectral_radius > calm.spectral_radius);
    assert!(edge.spectral_radius < 1.0);
    let notes = edge.cautions();
    assert_eq!(notes.len(), 1);
    assert!(
        notes[0].contains("edge of its stable range") && notes[0].contains("0.27"),
        "{}",
        notes[0]
    );
    // A 0-unstable formula (parasitic root −1.5... of 1/3, 1/2, −1, 1/6)
    // builds only with the opt-in, and the summary says so.
    let unstable = Formula::parse("1/3, 1/2, -1, 1/6").unwrap();
    let mut cfg = TrackerConfig::new(Algorithm::with_formula(unstable), Task::Planar, 0.01);
    assert!(SerialTracker::new(arm.clone(), cfg.clone()).is_err());
    cfg.law.stability = StabilityPolicy::AllowUnstable;
    let mut t = SerialTracker::new(arm.clone(), cfg).unwrap();
    let gain = t.gain_report();
    assert!(gain.zero_unstable && gain.spectral_radius > 1.0);
    assert!(gain.cautions()[0].contains("0-unstable"));
    // Its parasitic root grows the error and the commands by 1.5 per step:
    // the tracker's watch ends the run within 0.15 s, saying why.
    let e = run_closed_loop(
        &mut t,
        &path,
        &theta0,
        RunOptions {
            duration: 0.2,
            ..opts
        },
    )
    .unwrap_err();
    assert!(
        e.is_divergence() && e.to_string().contains("the loop diverges"),
        "{e}"
    );
    // NI has no gain to flag.
    let ni = summary(TrackerConfig::new(Algorithm::Newton, Task::Planar, 0.01)).gain;
    assert!(ni.cautions().is_empty() && ni.stable_range.is_none());
}

/// Singularities are judged without units: Example 1's arm with 1 cm links
/// (σ_min about 0.013 m, below any absolute threshold of the metre-sized
/// arm) is far from singular, so it is never damped and keeps its orders.
#[test]
fn a_centimetre_arm_keeps_its_order() {
    use zd_control::path::Clover;
    use zd_control::{Algorithm, SerialTracker, TrackerConfig};
    use zd_kinematics::{SerialChain, Task};
    for (scale, tolerance_orders) in [(1.0, 0.1), (0.01, 0.1)] {
        let arm = SerialChain::planar(&[scale; 5]).unwrap();
        let theta0 = [std::f64::consts::FRAC_PI_6; 5];
        let mut errors = Vec::new();
        let taus = [0.01, 0.005];
        for name in ["ZD-I", "ZD-III"] {
            for tau in taus {
                let config =
                    TrackerConfig::new(name.parse::<Algorithm>().unwrap(), Task::Planar, tau);
                let mut t = SerialTracker::new(arm.clone(), config).unwrap();
                let start = t.tip_pose(&theta0).unwrap().position;
                let path = Clover::through(start, 0.5 * scale, 10.0).unwrap();
                let r = zd_control::run_closed_loop(
                    &mut t,
                    &path,
                    &theta0,
                    RunOptions {
                        duration: 20.0,
                        record_trace: false,
                        tolerance: None,
                        ..RunOptions::default()
                    },
                )
                .unwrap();
                assert_eq!(r.damped_steps, 0, "scale {scale} {name}");
                assert_eq!(r.verdict, zd_control::Verdict::Tracked);
                errors.push(r.msste / scale);
            }
        }
        let slope = |a: f64, b: f64| (a / b).log2();
        assert!(
            (slope(errors[0], errors[1]) - 2.0).abs() < tolerance_orders,
            "{errors:?}"
        );
        assert!(
            (slope(errors[2], errors[3]) - 4.0).abs() < 0.15,
            "{errors:?}"
        );
    }
}

/// Three links of 0.5, 0.3 and 0.2 m about z, each joint limited to
/// `velocity` rad/s.
fn stretched_arm(velocity: f64) -> SerialChain {
    let link = |name: &str| format!("<link name=\"{name}\"/>");
    let joint = |name: &str, parent: &str, child: &str, x: f64| {
        format!(
            "<joint name=\"{name}\" type=\"revolute\"><parent link=\"{parent}\"/>\
             <child link=\"{child}\"/><origin xyz=\"{x} 0 0\"/><axis xyz=\"0 0 1\"/>\
             <limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"{velocity}\"/></joint>"
        )
    };
    let urdf = format!(
        "<robot name=\"stretched\">{}{}{}{}{}{}{}{}</robot>",
        link("base"),
        link("l1"),
        link("l2"),
        link("tip"),
        joint("j1", "base", "l1", 0.0),
        joint("j2", "l1", "l2", 0.5),
        joint("j3", "l2", "tip", 0.3),
        "<joint name=\"tool\" type=\"fixed\"><parent link=\"tip\"/><child link=\"end\"/>\
         <origin xyz=\"0.2 0 0\"/></joint><link name=\"end\"/>",
    );
    SerialChain::from_urdf_str(&urdf, &zd_kinematics::ChainSpec::default()).unwrap()
}

/// ZD-III on a 1 cm circle through the nearly stretched arm, 8 s at 1 ms.
fn near_stretch(velocity: f64, exact: bool, redundancy: Redundancy) -> RunSummary {
    let theta0 = [0.0, 0.06, 0.06];
    let mut cfg = TrackerConfig::new("ZD-III".parse().unwrap(), Task::Planar, 0.001)
        .with_exact_within_limits(exact)
        .with_redundancy(redundancy);
    cfg.law.derivative = Some(Derivative::Known);
    let mut t = SerialTracker::new(stretched_arm(velocity), cfg).unwrap();
    let start = t.tip_pose(&theta0).unwrap().position;
    let path = Circle::through(start, 0.01, 4.0).unwrap();
    run_closed_loop(&mut t, &path, &theta0, RunOptions::new(8.0)).unwrap()
}

#[test]
fn near_a_singularity_the_exact_step_is_taken_when_the_joints_can_take_it() {
    let (within, always) = (true, false);
    let none = Redundancy::NONE;
    let posture = Redundancy::default().with_posture(1.0);
    let manip = Redundancy::default().with_manipulability(1.0);
    for (label, velocity, exact, redundancy) in [
        ("exact", 3.0, within, none),
        ("exact, posture", 3.0, within, posture),
        ("exact, manipulability", 3.0, within, manip),
        ("damped", 3.0, always, none),
        ("damped, posture", 3.0, always, posture),
        ("damped, manipulability", 3.0, always, manip),
        // 0.05 rad/s: the joints cannot take the exact steps, so they are damped.
        ("slow joints", 0.05, within, none),
    ] {
        let r = near_stretch(velocity, exact, redundancy);
        println!(
            "{label}: msste {:.3e} m, damped {} of {} steps, min sigma {:.3e}, verdict {:?}",
            r.msste, r.damped_steps, r.steps, r.min_sigma, r.verdict
        );
        // The whole circle lies below the damping threshold.
        assert!(r.min_sigma < 0.03, "{label}: {}", r.min_sigma);
        if label.starts_with("exact") {
            // Every step within 3 rad/s: none damped, the objectives' null
            // space projection exact too, ZD-III at its accuracy.
            assert_eq!(
                (r.damped_steps, r.verdict),
                (0, Verdict::Tracked),
                "{label}"
            );
            assert!(r.msste < 1e-11, "{label}: {}", r.msste);
        } else {
            // Damped every time the path nears the stretch: the task misses.
            assert!(r.damped_steps > 1000, "{label}: {}", r.damped_steps);
            assert!(
                r.msste > 1e-5 && r.msste.is_finite(),
                "{label}: {}",
                r.msste
            );
        }
    }
}
