//! Runs through simulated plants (docs/real-plants.md): the ideal plant is
//! the runner of old to the bit; a first-order servo reproduces the lag
//! that pybullet's position control measured on the Panda.

use std::sync::Arc;

use zd_control::{
    run_closed_loop, ActuatorModel, Algorithm, Circle, ControlError, HistorySource, RunOptions,
    RunSummary, SerialChain, SerialTracker, ServoEstimate, SimulatedActuator, Task, TrackerConfig,
    Verdict,
};
use zd_core::convergence::loglog_slope;
use zd_kinematics::samples;

/// A 5 cm circle at 0.0785 m/s (period 4 s) on the Panda's position task
/// at 1 kHz, 8 s, through `plant`, with the paper's law.
fn run(chain: &Arc<SerialChain>, algorithm: &str, plant: SimulatedActuator) -> RunSummary {
    run_knowing(chain, algorithm, 1e-3, ActuatorModel::default(), plant)
}

#[test]
fn the_ideal_plant_is_the_runner_of_old() {
    let chain = Arc::new(samples::panda().unwrap());
    let a = run(&chain, "ZD-III", SimulatedActuator::default());
    assert!(a.plant.is_ideal() && a.msste < 1e-11, "{}", a.msste);
}

#[test]
fn a_first_order_servo_lags_as_measured_in_physics() {
    let chain = Arc::new(samples::panda().unwrap());
    let (tau, v, kp, h) = (1e-3, 2.0 * std::f64::consts::PI * 0.05 / 4.0, 0.1, 0.1);
    let servo = SimulatedActuator::default().with_servo_gain(kp);
    // The lag model fitted to pybullet (docs/real-plants.md): NI τv/kp, ZD-I
    // (1 − kp)τv/(kp h), ZD-III (8/18)(1 − kp)τv/(kp h).
    for (name, model) in [
        ("NI", tau * v / kp),
        ("ZD-I", (1.0 - kp) * tau * v / (kp * h)),
        ("ZD-III", 8.0 / 18.0 * (1.0 - kp) * tau * v / (kp * h)),
    ] {
        let r = run(&chain, name, servo);
        eprintln!("{name}: MSSTE {:.4e} m, lag model {model:.4e} m", r.msste);
        assert!(
            (r.msste / model - 1.0).abs() < 0.05,
            "{name}: {} vs {model}",
            r.msste
        );
    }
}

#[test]
fn latency_noise_and_counts_are_seeded_and_cost_accuracy() {
    let chain = Arc::new(samples::panda().unwrap());
    let ideal = run(&chain, "ZD-III", SimulatedActuator::default()).msste;
    // One step of latency the law is not told of: the loop runs away (the
    // error reaches 0.27 m by 0.075 s), and the tracker's watch ends it
    // within 0.1 s, saying so.
    let late = try_run_knowing(
        &chain,
        "ZD-III",
        1e-3,
        ActuatorModel::default(),
        SimulatedActuator::default().with_latency(1),
    )
    .unwrap_err();
    match &late {
        ControlError::AtStep { time, error, .. } => {
            assert!(*time < 0.1, "{late}");
            assert!(matches!(**error, ControlError::Diverging { .. }), "{late}");
        }
        other => panic!("{other}"),
    }
    assert!(late.is_divergence() && late.to_string().contains("the loop diverges"));
    // Told of it, the law predicts across it and tracks.
    let told = run_knowing(
        &chain,
        "ZD-III",
        1e-3,
        ActuatorModel::default().with_latency(1),
        SimulatedActuator::default().with_latency(1),
    );
    assert!(told.msste < 1e-9, "{}", told.msste);
    let noisy = SimulatedActuator::default()
        .with_noise(1e-5, 3)
        .with_quantization(1e-6);
    let (a, b) = (run(&chain, "ZD-III", noisy), run(&chain, "ZD-III", noisy));
    assert_eq!(a.final_theta, b.final_theta, "the same seed, the same run");
    assert!(a.msste > 1e3 * ideal && a.msste < 1e-3, "{}", a.msste);
    let other = run(&chain, "ZD-III", noisy.with_noise(1e-5, 4));
    assert_ne!(other.final_theta, a.final_theta);
}

/// The circle of [`run`] at sampling gap `tau`, with a law that knows `model`.
fn run_knowing(
    chain: &Arc<SerialChain>,
    algorithm: &str,
    tau: f64,
    model: ActuatorModel,
    plant: SimulatedActuator,
) -> RunSummary {
    try_run_knowing(chain, algorithm, tau, model, plant).unwrap()
}

/// [`run_knowing`], its error kept.
fn try_run_knowing(
    chain: &Arc<SerialChain>,
    algorithm: &str,
    tau: f64,
    model: ActuatorModel,
    plant: SimulatedActuator,
) -> zd_control::Result<RunSummary> {
    let config = TrackerConfig::default()
        .with_algorithm(algorithm.parse::<Algorithm>().unwrap())
        .with_task(Task::Position)
        .with_tau(tau)
        .with_model(model);
    let mut t = SerialTracker::new(Arc::clone(chain), config).unwrap();
    let q0 = samples::PANDA_READY;
    let start = t.tip_pose(&q0).unwrap().position;
    let circle = Circle::through(start, 0.05, 4.0).unwrap();
    run_closed_loop(&mut t, &circle, &q0, RunOptions::new(8.0).with_plant(plant))
}

#[test]
fn a_law_that_knows_its_servo_keeps_its_order() {
    let chain = Arc::new(samples::panda().unwrap());
    let servo = SimulatedActuator::default().with_servo_gain(0.1);
    let taus = [0.01, 0.005, 0.0025, 0.001];
    let knowing = ActuatorModel::default().with_servo_gain(0.1);
    let errors: Vec<f64> = taus
        .iter()
        .map(|&tau| run_knowing(&chain, "ZD-III", tau, knowing.clone(), servo).msste)
        .collect();
    let slope = loglog_slope(&taus, &errors, 1e-14).unwrap();
    eprintln!("ZD-III knowing its servo: {errors:?}, slope {slope:.2}");
    assert!(slope >= 3.5, "slope {slope}: {errors:?}");
    assert!(errors[3] < 1e-11, "{errors:?}");
    // Commanded history alone adds integral action: order 2 (measured in
    // physics: 1.3e-5 m at 1 ms).
    let commanded = ActuatorModel::default().with_history(HistorySource::Commanded);
    let c: Vec<f64> = [0.002, 0.001]
        .iter()
        .map(|&tau| run_knowing(&chain, "ZD-III", tau, commanded.clone(), servo).msste)
        .collect();
    eprintln!("ZD-III with commanded history: {c:?}");
    assert!(c[1] < 3e-5 && c[1] > 3e-6, "{c:?}");
    let slope = (c[0] / c[1]).log2();
    assert!((slope - 2.0).abs() < 0.3, "slope {slope}: {c:?}");
    // The paper's law on the ideal plant is untouched by the default model.
    let ideal = run_knowing(
        &chain,
        "ZD-III",
        0.001,
        ActuatorModel::default(),
        SimulatedActuator::default(),
    );
    assert!(ideal.msste < 1e-11);
}

#[test]
fn a_servo_gain_known_wrong_by_a_fifth_leaves_a_lag_or_fails_loudly() {
    let chain = Arc::new(samples::panda().unwrap());
    let servo = SimulatedActuator::default().with_servo_gain(0.1);
    let mut results = Vec::new();
    for kp in [0.12, 0.08] {
        for history in [HistorySource::Measured, HistorySource::Commanded] {
            let model = ActuatorModel::default()
                .with_servo_gain(kp)
                .with_history(history);
            let r = try_run_knowing(&chain, "ZD-III", 0.001, model, servo);
            match &r {
                Ok(r) => eprintln!(
                    "servo gain known as {kp} (truth 0.1), {history} history: MSSTE {:.3e} m, {}",
                    r.msste, r.verdict
                ),
                Err(e) => eprintln!("servo gain known as {kp} (truth 0.1), {history} history: {e}"),
            }
            results.push(r);
        }
    }
    // Known 20 % high: the command falls short, a lag is left, far below
    // the 3.1e-3 m of the law that does not know its servo.
    let msste = |r: &zd_control::Result<RunSummary>| r.as_ref().unwrap().msste;
    assert!(msste(&results[0]) < 1e-4 && msste(&results[1]) < 1e-6);
    // Known 20 % low: every command overshoots by a quarter. Stepping from
    // the measurement, the loop is lost and the health watch ends the run
    // within a third of a second; stepping from its own targets, the law
    // absorbs it.
    match &results[2] {
        Err(ControlError::AtStep { time, error, .. }) => {
            assert!(matches!(**error, ControlError::Diverging { .. }), "{error}");
            assert!(*time < 0.35, "{time}");
        }
        other => panic!("the run should have diverged: {other:?}"),
    }
    assert!(msste(&results[3]) < 1e-6, "{}", msste(&results[3]));
}

#[test]
fn a_servo_gain_estimated_online_keeps_the_order_and_a_reset_forgets_it() {
    let chain = Arc::new(samples::panda().unwrap());
    let servo = SimulatedActuator::default().with_servo_gain(0.1);
    let taus = [0.01, 0.005, 0.0025, 0.001];
    let estimating = ActuatorModel::default().with_estimated_servo_gain(ServoEstimate::default());
    let runs: Vec<RunSummary> = taus
        .iter()
        .map(|&tau| run_knowing(&chain, "ZD-III", tau, estimating.clone(), servo))
        .collect();
    let errors: Vec<f64> = runs.iter().map(|r| r.msste).collect();
    let slope = loglog_slope(&taus, &errors, 1e-14).unwrap();
    eprintln!("ZD-III estimating its servo: {errors:?}, slope {slope:.2}");
    assert!(slope >= 3.5, "slope {slope}: {errors:?}");
    for r in &runs {
        let kp = r.servo_gain.unwrap();
        assert!((kp - 0.1).abs() < 1e-9, "estimated {kp}");
        assert_eq!(r.verdict, Verdict::Tracked);
    }
    // Across a latency, from noisy measurements: the estimate stays close
    // and the error is the noise's, not the lag's.
    let late = servo.with_latency(2).with_noise(1e-5, 5);
    let model = estimating.clone().with_latency(2);
    let r = run_knowing(&chain, "ZD-III", 0.001, model, late);
    let kp = r.servo_gain.unwrap();
    eprintln!(
        "latency 2, noise 1e-5: estimate {kp}, MSSTE {:.3e} m",
        r.msste
    );
    assert!((kp - 0.1).abs() < 0.01, "estimated {kp}");
    assert!(r.msste < 3e-4, "{}", r.msste);
    // A reset forgets the estimate: "not identified" until one is accepted.
    let config = TrackerConfig::default()
        .with_task(Task::Position)
        .with_model(estimating);
    let mut t = SerialTracker::new(Arc::clone(&chain), config).unwrap();
    let q0 = samples::PANDA_READY;
    let start = t.tip_pose(&q0).unwrap().position;
    let circle = Circle::through(start, 0.05, 4.0).unwrap();
    let options = RunOptions::new(2.0).with_plant(servo);
    let first = run_closed_loop(&mut t, &circle, &q0, options).unwrap();
    assert!((first.servo_gain.unwrap() - 0.1).abs() < 1e-6);
    t.reset();
    assert_eq!(t.servo_gain(), None);
}

#[test]
fn an_estimate_outside_its_bound_is_not_taken() {
    // A servo slower than the bound accepts: the estimate never leaves its
    // initial 1, the law lags like the paper's, and the run says it failed.
    let chain = Arc::new(samples::panda().unwrap());
    let slow = SimulatedActuator::default().with_servo_gain(0.005);
    let bound = ServoEstimate {
        min_gain: 0.01,
        ..ServoEstimate::default()
    };
    let model = ActuatorModel::default().with_estimated_servo_gain(bound);
    let r = run_knowing(&chain, "ZD-III", 0.001, model, slow);
    // Never accepted, the estimate is "not identified", not its initial guess.
    assert_eq!(r.servo_gain, None);
    assert_eq!(r.verdict, Verdict::Failed, "{}", r.msste);
    // Allowed down to 0.001 it finds the gain and tracks.
    let wide = ActuatorModel::default().with_estimated_servo_gain(ServoEstimate {
        min_gain: 0.001,
        ..bound
    });
    let r = run_knowing(&chain, "ZD-III", 0.001, wide, slow);
    assert!((r.servo_gain.unwrap() - 0.005).abs() < 1e-9);
    assert_eq!(r.verdict, Verdict::Tracked, "{}", r.msste);
    // Settings out of range are refused by name.
    for (bad, what) in [
        (ServoEstimate { window: 1, ..bound }, "window"),
        (
            ServoEstimate {
                min_gain: 0.0,
                ..bound
            },
            "min_gain",
        ),
        (
            ServoEstimate {
                initial: 2.0,
                ..bound
            },
            "initial",
        ),
    ] {
        let config = TrackerConfig::default()
            .with_model(ActuatorModel::default().with_estimated_servo_gain(bad));
        let e = SerialTracker::new(Arc::clone(&chain), config)
            .unwrap_err()
            .to_string();
        assert!(e.contains(what), "{e}");
    }
}

#[test]
fn a_bad_model_is_refused() {
    let chain = Arc::new(samples::panda().unwrap());
    let config = TrackerConfig::default().with_model(ActuatorModel::default().with_servo_gain(0.0));
    let e = SerialTracker::new(chain, config).unwrap_err().to_string();
    assert!(e.contains("servo_gain"), "{e}");
}

#[test]
fn measurement_noise_is_amplified_by_the_formula_and_less_from_its_own_targets() {
    let chain = Arc::new(samples::panda().unwrap());
    let sigma = 1e-5;
    let noisy = SimulatedActuator::default().with_noise(sigma, 11);
    let mut out = Vec::new();
    for name in ["NI", "ZD-III"] {
        for history in [HistorySource::Measured, HistorySource::Commanded] {
            let model = ActuatorModel::default().with_history(history);
            let r = run_knowing(&chain, name, 0.001, model, noisy);
            eprintln!(
                "{name}, {history} history, noise {sigma:e} rad: MSSTE {:.3e} m",
                r.msste
            );
            out.push(r.msste);
        }
    }
    // NI's error stays its lag τv (7.85e-5 m): immune to the noise to first
    // order. ZD-III's is the noise, amplified by the formula it steps with
    // (its ideal-plant error is 1e-12 m); stepping from its own targets it
    // sees about a quarter of it.
    assert!((out[0] / 7.854e-5 - 1.0).abs() < 0.05, "{out:?}");
    assert!(out[2] > 1e-6 && out[2] < 1e-4, "{out:?}");
    assert!(out[3] < out[2] / 3.0, "{out:?}");
}

#[test]
fn a_law_that_knows_the_latency_predicts_across_it() {
    let chain = Arc::new(samples::panda().unwrap());
    let taus = [0.01, 0.005, 0.0025, 0.001];
    for (plant, model) in [
        (
            SimulatedActuator::default().with_latency(2),
            ActuatorModel::default().with_latency(2),
        ),
        (
            SimulatedActuator::default()
                .with_latency(1)
                .with_servo_gain(0.1),
            ActuatorModel::default()
                .with_latency(1)
                .with_servo_gain(0.1),
        ),
    ] {
        // The paper's law, not told: it runs away (two steps of latency,
        // ended by the health watch) or lags.
        let blind = try_run_knowing(&chain, "ZD-III", 0.001, ActuatorModel::default(), plant);
        let errors: Vec<f64> = taus
            .iter()
            .map(|&tau| run_knowing(&chain, "ZD-III", tau, model.clone(), plant).msste)
            .collect();
        let slope = loglog_slope(&taus, &errors, 1e-14).unwrap();
        let blind = match blind {
            Ok(r) => r.msste,
            Err(e) => {
                assert!(e.is_divergence() && plant.latency == 2, "{plant}: {e}");
                f64::INFINITY
            }
        };
        eprintln!(
            "plant {plant}: the paper's law {blind:.3e} m; knowing it {errors:?}, slope {slope:.2}"
        );
        assert!(slope >= 3.5, "{plant}: slope {slope}: {errors:?}");
        assert!(
            errors[3] < 1e-10 && blind > 1e4 * errors[3],
            "{plant}: {errors:?}"
        );
    }
}

#[test]
fn motion_limits_hold_the_command_stream_and_a_ramp_starts_it_from_rest() {
    use zd_control::path::StartRamp;
    use zd_control::{MotionLimits, MotionPolicy};
    let chain = Arc::new(samples::panda().unwrap());
    let q0 = samples::PANDA_READY;
    let limits = MotionLimits {
        velocity: vec![2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61],
        acceleration: vec![15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0],
        jerk: vec![7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0],
        policy: MotionPolicy::Scale,
        position_margin: 0.0,
    };
    let run = |limited: bool, ramp: f64| {
        let config = TrackerConfig::default().with_task(Task::Position);
        let mut t = SerialTracker::new(Arc::clone(&chain), config).unwrap();
        if limited {
            t = t.with_motion_limits(&limits).unwrap();
        }
        let start = t.tip_pose(&q0).unwrap().position;
        let circle = StartRamp::new(Circle::through(start, 0.05, 4.0).unwrap(), ramp).unwrap();
        run_closed_loop(&mut t, &circle, &q0, RunOptions::new(8.0)).unwrap()
    };
    let worst = |r: &RunSummary| {
        let ratio = |p: &[f64], l: &[f64]| p.iter().zip(l).map(|(a, b)| a / b).fold(0.0, f64::max);
        [
            ratio(&r.peak_velocity, &limits.velocity),
            ratio(&r.peak_acceleration, &limits.acceleration),
            ratio(&r.peak_jerk, &limits.jerk),
        ]
    };
    let free = run(false, 0.0);
    let held = run(true, 0.0);
    let ramped = run(true, 0.5);
    eprintln!(
        "peak/limit free {:?}, held {:?} ({} events), ramped {:?} ({} events)",
        worst(&free),
        worst(&held),
        held.limit_events,
        worst(&ramped),
        ramped.limit_events
    );
    assert!(worst(&free)[1] > 10.0 && worst(&free)[2] > 20.0);
    assert!(worst(&held).iter().all(|&x| x <= 1.0 + 1e-9));
    assert!(
        held.limit_events > 0 && held.msste < 1e-11,
        "{}",
        held.msste
    );
    assert_eq!(ramped.limit_events, 0);
    assert!(worst(&ramped).iter().all(|&x| x < 0.2));
    assert!(ramped.msste < 1e-11);
    // Limits for the wrong number of joints are refused.
    let t = SerialTracker::new(Arc::clone(&chain), TrackerConfig::default()).unwrap();
    assert!(t
        .with_motion_limits(&MotionLimits::none(6, MotionPolicy::Scale))
        .is_err());
}

#[test]
fn a_servo_time_constant_is_a_gain_per_step_that_the_estimate_finds() {
    let chain = Arc::new(samples::panda().unwrap());
    let time_constant = 0.02;
    let lagging = SimulatedActuator::default().with_servo_time_constant(time_constant);
    let estimating = ActuatorModel::default().with_estimated_servo_gain(ServoEstimate::default());
    let taus = [0.01, 0.005, 0.0025, 0.001];
    let mut errors = Vec::new();
    for &tau in &taus {
        let kp = -(-tau / time_constant).exp_m1();
        // The time constant is the gain 1 − exp(−τ/T) per step, to the bit.
        let a = run_knowing(&chain, "NI", tau, ActuatorModel::default(), lagging);
        let b = run_knowing(
            &chain,
            "NI",
            tau,
            ActuatorModel::default(),
            SimulatedActuator::default().with_servo_gain(kp),
        );
        assert_eq!(a.final_theta, b.final_theta);
        let r = run_knowing(&chain, "ZD-III", tau, estimating.clone(), lagging);
        let found = r.servo_gain.unwrap();
        assert!((found - kp).abs() < 1e-9 * kp, "tau {tau}: {found} vs {kp}");
        errors.push(r.msste);
    }
    let slope = loglog_slope(&taus, &errors, 1e-14).unwrap();
    eprintln!("ZD-III estimating a 20 ms servo: {errors:?}, slope {slope:.2}");
    assert!(slope >= 3.5, "{errors:?}");
}
