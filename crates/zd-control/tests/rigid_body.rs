//! A law whose model is the arm's PD servos on its rigid body
//! ([`zd_core::RigidPd`]; docs/real-plants.md, "The arm's own dynamics"),
//! on a plant simulated here as a physics engine would: the URDF's mass
//! matrix and bias forces recomputed every substep of 1 ms,
//! `(M + δKv)(v' − v) = δ(Kp(c − q) − Kv v − b)`, `q' = q + δv'`. The law
//! holds them over a step; the order stays.

use nalgebra::{DMatrix, DVector, Vector3};
use zd_control::path::{Circle, DesiredPath, StartRamp};
use zd_control::{ActuatorModel, Algorithm, SerialTracker, TrackerConfig};
use zd_core::convergence::loglog_slope;
use zd_core::{RigidPd, SecondOrderModel};
use zd_kinematics::{ChainSpec, SerialChain, Task};

/// Three joints with off-axis masses, a hand fixed to the last.
const ARM: &str = r#"<robot name="arm3">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0 0.01 0.12"/><mass value="3.0"/>
    <inertia ixx="0.03" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.01"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.15 0 0.01" rpy="0.2 0 0.1"/><mass value="2.0"/>
    <inertia ixx="0.004" ixy="0" ixz="0.0002" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="c"><inertial><origin xyz="0.12 0.01 0"/><mass value="1.2"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.008" iyz="0.0001" izz="0.008"/></inertial></link>
  <link name="hand"><inertial><origin xyz="0 0 0.03"/><mass value="0.6"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0008"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="3" effort="100"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 0.25" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="3" effort="100"/></joint>
  <joint name="j3" type="revolute"><parent link="b"/><child link="c"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="3" effort="100"/></joint>
  <joint name="jh" type="fixed"><parent link="c"/><child link="hand"/><origin xyz="0.25 0 0"/></joint>
</robot>"#;

const KP: [f64; 3] = [900.0, 900.0, 400.0];
const KV: [f64; 3] = [90.0, 90.0, 40.0];
const GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);
const TAUS: [f64; 3] = [0.005, 0.002, 0.001];

fn arm() -> SerialChain {
    SerialChain::from_urdf_str(ARM, &ChainSpec::new(Some("base"), Some("hand"))).unwrap()
}

/// The engine's step: `substeps` of `dt` from `(q, v)` under `command`.
fn engine(
    chain: &SerialChain,
    q: &mut [f64],
    v: &mut [f64],
    command: &[f64],
    dt: f64,
    substeps: usize,
) {
    let mut data = chain.data();
    let (mut m, mut b) = ([0.0; 9], [0.0; 3]);
    for _ in 0..substeps {
        chain.mass_matrix(&mut data, q, &mut m).unwrap();
        chain
            .bias_forces(&mut data, q, v, &GRAVITY, &mut b)
            .unwrap();
        let mut a = DMatrix::from_row_slice(3, 3, &m);
        let rhs = DVector::from_iterator(
            3,
            (0..3).map(|i| dt * (KP[i] * (command[i] - q[i]) - KV[i] * v[i] - b[i])),
        );
        for i in 0..3 {
            a[(i, i)] += dt * KV[i];
        }
        let dv = a.lu().solve(&rhs).unwrap();
        for i in 0..3 {
            v[i] += dv[i];
            q[i] += dt * v[i];
        }
    }
}

/// What the law is told of the servos.
#[derive(Clone, Copy, PartialEq)]
enum Told {
    Nothing,
    Gains,
    /// A guess of the gains (kp and kv times these), identified online.
    Guess(f64, f64),
}

/// The largest tip error over the second half of a 6 s run at `tau`, the
/// commands `latency` steps late (the model told so), and the tracker.
fn run_with(algorithm: &str, told: Told, tau: f64, latency: usize) -> (f64, SerialTracker) {
    run_engine(algorithm, told, tau, latency, (1e-3, false))
}

/// [`run_with`] with the engine's physics in steps of `physics.0`, the model
/// told them and following them (`physics.1`: `RigidPd::follow_substeps`).
fn run_engine(
    algorithm: &str,
    told: Told,
    tau: f64,
    latency: usize,
    physics: (f64, bool),
) -> (f64, SerialTracker) {
    let chain = arm();
    let substeps = (tau / physics.0).round() as usize;
    let mut model = ActuatorModel::default().with_latency(latency);
    let (gp, gv, identify) = match told {
        Told::Guess(p, v) => (p, v, Some(zd_core::RigidEstimate::default())),
        _ => (1.0, 1.0, None),
    };
    if told != Told::Nothing {
        model = model.with_second_order(SecondOrderModel::Rigid(RigidPd {
            kp: KP.iter().map(|k| k * gp).collect(),
            kv: KV.iter().map(|k| k * gv).collect(),
            euler_substeps: substeps,
            gravity: GRAVITY.into(),
            identify,
            follow_substeps: physics.1,
            effort: None,
        }));
    }
    let config = TrackerConfig::new(algorithm.parse::<Algorithm>().unwrap(), Task::Position, tau)
        .with_model(model);
    let mut t = SerialTracker::new(chain.clone(), config).unwrap();
    let (mut q, mut v) = ([0.3, 0.9, -1.2], [0.0; 3]);
    // At rest under gravity: the servos hold the start against it.
    let mut hold = [0.0; 3];
    chain
        .bias_forces(&mut chain.data(), &q, &[0.0; 3], &GRAVITY, &mut hold)
        .unwrap();
    let held: Vec<f64> = (0..3).map(|i| q[i] + hold[i] / KP[i]).collect();
    let start = t.tip_pose(&q).unwrap().position;
    let path = StartRamp::new(Circle::through(start, 0.03, 3.0).unwrap(), 0.5).unwrap();
    let mut in_flight = vec![held.clone(); latency];
    let (steps, mut worst) = ((6.0 / tau).round() as usize, 0.0f64);
    let mut command = [0.0; 3];
    for k in 0..steps {
        let sample = path.sample((k + latency) as f64 * tau);
        if matches!(told, Told::Guess(..)) {
            // Identifying, the law reads the joints' velocity too (over
            // several substeps the positions alone do not give it).
            t.measure_velocity(&v).unwrap();
        }
        t.step(&sample, &q, &mut command).unwrap();
        in_flight.push(command.to_vec());
        let acting = in_flight.remove(0);
        engine(
            &chain,
            &mut q,
            &mut v,
            &acting,
            tau / substeps as f64,
            substeps,
        );
        let err =
            (t.tip_pose(&q).unwrap().position - path.sample((k + 1) as f64 * tau).position).norm();
        if k >= steps / 2 {
            worst = worst.max(err);
        }
    }
    (worst, t)
}

fn run(algorithm: &str, rigid: bool, tau: f64, latency: usize) -> f64 {
    let told = if rigid { Told::Gains } else { Told::Nothing };
    run_with(algorithm, told, tau, latency).0
}

#[test]
fn told_the_rigid_body_zd3_keeps_its_order_and_ni_lags() {
    let zd3: Vec<f64> = TAUS
        .iter()
        .map(|&tau| run("ZD-III", true, tau, 0))
        .collect();
    let ni = run("NI", false, 1e-3, 0);
    let slope = loglog_slope(&TAUS, &zd3, 0.0).unwrap();
    eprintln!("ZD-III told {zd3:?} (slope {slope}), NI {ni}");
    assert!(slope >= 3.5, "{zd3:?}: slope {slope}");
    assert!(zd3[2] * 1e4 < ni, "{zd3:?} vs NI {ni}");
    // Untold, the paper's law lags by the servos' time: no order.
    let untold: Vec<f64> = TAUS
        .iter()
        .map(|&tau| run("ZD-III", false, tau, 0))
        .collect();
    assert!(
        loglog_slope(&TAUS, &untold, 0.0).unwrap().abs() < 0.5,
        "{untold:?}"
    );
}

#[test]
fn physics_substeps_finer_than_the_step_keep_the_order_when_the_model_follows_them() {
    // The engine in 0.1 ms substeps (docs/real-plants.md, "Physics substeps
    // finer than the control step"): holding M and b over the step costs
    // the order; following them keeps it, down to the one-substep error.
    let runs = |follow: bool| -> Vec<f64> {
        TAUS.iter()
            .map(|&tau| run_engine("ZD-III", Told::Gains, tau, 0, (1e-4, follow)).0)
            .collect()
    };
    let (held, followed) = (runs(false), runs(true));
    let (s_held, s_followed) = (
        loglog_slope(&TAUS, &held, 0.0).unwrap(),
        loglog_slope(&TAUS, &followed, 0.0).unwrap(),
    );
    let one = run("ZD-III", true, 1e-3, 0);
    eprintln!("held {held:?} ({s_held}), followed {followed:?} ({s_followed}), one substep {one}");
    assert!(s_followed >= 3.8, "{followed:?}: slope {s_followed}");
    assert!(s_held < s_followed - 0.3, "{held:?} {followed:?}");
    assert!(
        followed[2] < 2.0 * one && followed[2] * 10.0 < held[2],
        "{followed:?} {held:?} {one}"
    );
}

#[test]
fn told_a_step_of_latency_the_rigid_body_model_predicts_across_it() {
    let zd3 = run("ZD-III", true, 1e-3, 1);
    let ni = run("NI", false, 1e-3, 1);
    assert!(zd3 * 1e3 < ni, "{zd3} vs NI {ni}");
}

#[test]
fn the_gains_identified_online_from_a_guess_reach_the_servos_and_the_order() {
    // From kp 30 % too stiff and kv 30 % too soft.
    let runs: Vec<(f64, SerialTracker)> = TAUS
        .iter()
        .map(|&tau| run_with("ZD-III", Told::Guess(1.3, 0.7), tau, 0))
        .collect();
    let errors: Vec<f64> = runs.iter().map(|r| r.0).collect();
    let slope = loglog_slope(&TAUS, &errors, 0.0).unwrap();
    eprintln!("ZD-III identified {errors:?} (slope {slope})");
    assert!(slope >= 3.5, "{errors:?}: slope {slope}");
    let gains = runs[2].1.identified_gains().unwrap();
    for (g, (kp, kv)) in gains.iter().zip(KP.iter().zip(&KV)) {
        let g = g.unwrap();
        assert!(
            (g.kp / kp - 1.0).abs() < 1e-5 && (g.kv / kv - 1.0).abs() < 1e-5,
            "{g:?}"
        );
        assert_eq!(g.trust, 1.0);
    }
    // Told the gains, the tracker has none to identify.
    assert!(run_with("ZD-III", Told::Gains, 1e-3, 0)
        .1
        .identified_gains()
        .is_none());
}

#[test]
fn a_measured_velocity_needs_a_rigid_body_model() {
    let config = TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), Task::Position, 1e-3);
    let mut t = SerialTracker::new(arm(), config).unwrap();
    let e = t.measure_velocity(&[0.0; 3]).unwrap_err().to_string();
    assert!(e.contains("only a rigid-body servo's model reads"), "{e}");
}

#[test]
fn an_estimate_not_accepted_in_twice_its_window_is_flagged() {
    // Held still, the arm does not excite its gains: no fit is accepted,
    // and after 2 x 100 steps the watch says so (the law runs on its guess).
    let model = ActuatorModel::default().with_second_order(SecondOrderModel::Rigid(RigidPd {
        kp: KP.to_vec(),
        kv: KV.to_vec(),
        euler_substeps: 1,
        gravity: [0.0; 3],
        identify: Some(zd_core::RigidEstimate::default()),
        follow_substeps: false,
        effort: None,
    }));
    let config = TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), Task::Position, 1e-3)
        .with_model(model);
    let mut t = SerialTracker::new(arm(), config).unwrap();
    let q = [0.3, 0.9, -1.2];
    let hold = zd_control::path::PathSample::translational(
        t.tip_pose(&q).unwrap().position,
        Vector3::zeros(),
    );
    let mut next = [0.0; 3];
    let flags: Vec<bool> = (0..300)
        .map(|_| {
            t.measure_velocity(&[0.0; 3]).unwrap();
            t.step(&hold, &q, &mut next).unwrap().health.unidentified
        })
        .collect();
    assert!(
        !flags[199] && flags[200] && flags[299],
        "first flagged at {:?}",
        flags.iter().position(|f| *f)
    );
    let info = t.step(&hold, &q, &mut next).unwrap();
    assert!(!info.health.healthy());
    assert!(info
        .health
        .warnings()
        .iter()
        .any(|w| w.contains("not been accepted")));
    assert!(t.identified_gains().unwrap().iter().all(Option::is_none));
}

#[test]
fn a_guess_is_never_reported_as_identified_unless_the_motion_confirms_it() {
    // From guesses 3x too stiff (kv 3x or right), and a good one: each
    // ends identified near the truth, or not identified with its reason;
    // never the guess itself with full trust. (A guess too soft makes the
    // commands overshoot: the watch ends that loop.)
    let mut reasons = Vec::new();
    for (gp, gv) in [(3.0, 3.0), (3.0, 1.0), (1.3, 0.7)] {
        let (_, t) = run_with("ZD-III", Told::Guess(gp, gv), 1e-3, 0);
        let gains = t.identified_gains().unwrap();
        for (i, g) in gains.iter().enumerate() {
            match g {
                Some(g) => {
                    let (ep, ev) = (g.kp / KP[i] - 1.0, g.kv / KV[i] - 1.0);
                    eprintln!("guess x({gp:.2}, {gv:.2}) joint {i}: kp {ep:+.2e}, kv {ev:+.2e}, unexplained {:.2e}", g.unexplained);
                    assert!(ep.abs() < 0.05 && ev.abs() < 0.05, "{g:?}");
                    assert!(g.unexplained.is_finite() && g.unexplained < 0.5, "{g:?}");
                }
                None => {
                    let why = t.not_identified().expect("a reason");
                    eprintln!(
                        "guess x({gp:.2}, {gv:.2}) joint {i}: not identified: {}",
                        why.reason()
                    );
                    reasons.push((gp, gv, why));
                }
            }
        }
    }
    // The 3x guesses stay out of the range the fit may take (the fit of
    // the linearised predictions overshoots): not identified, and said so.
    assert!(reasons.iter().any(|r| r.0 == 3.0), "{reasons:?}");
    assert!(
        reasons.iter().all(|r| r.0 == 3.0),
        "the good guess is identified: {reasons:?}"
    );
}

#[test]
fn absurd_gains_and_gravity_are_refused_and_a_model_state_gone_infinite_is_a_divergence() {
    let rigid = |kp: f64, kv: f64, gravity: [f64; 3]| {
        let model = ActuatorModel::default().with_second_order(SecondOrderModel::Rigid(RigidPd {
            kp: vec![kp; 3],
            kv: vec![kv; 3],
            euler_substeps: 1,
            gravity,
            identify: Some(zd_core::RigidEstimate::default()),
            follow_substeps: false,
            effort: None,
        }));
        let config =
            TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), Task::Position, 1e-3)
                .with_model(model);
        SerialTracker::new(arm(), config)
    };
    for (kp, kv, g, says) in [
        (
            1e-9,
            1e9,
            [0.0, 0.0, -9.81],
            "servo kp = 0.000000001 is invalid",
        ),
        (
            900.0,
            1e9,
            [0.0, 0.0, -9.81],
            "servo kv = 1000000000 is invalid",
        ),
        (900.0, 90.0, [0.0, 0.0, -1e300], "servo gravity"),
    ] {
        let e = rigid(kp, kv, g).unwrap_err().to_string();
        assert!(e.contains(says), "{e}");
    }
    // A measured velocity so large that the arm's bias forces overflow:
    // the model's state is gone, and the loop says so as a divergence.
    let mut t = rigid(900.0, 90.0, [0.0, 0.0, -9.81]).unwrap();
    let q = [0.3, 0.9, -1.2];
    let hold = zd_control::path::PathSample::translational(
        t.tip_pose(&q).unwrap().position,
        Vector3::zeros(),
    );
    t.measure_velocity(&[1e200; 3]).unwrap();
    let e = t.step(&hold, &q, &mut [0.0; 3]).unwrap_err();
    assert!(e.is_divergence(), "{e}");
    assert!(
        e.to_string()
            .contains("model's own state is no longer finite"),
        "{e}"
    );
}
