//! Runs through a second-order servo, a PD loop on a rigid body per joint
//! (docs/real-plants.md, "Second-order actuators"): the paper's law loses
//! its order there; told the actuator's parameters, or identifying them
//! online, it keeps it.

use std::sync::Arc;

use zd_control::path::StartRamp;
use zd_control::{
    run_closed_loop, ActuatorModel, Algorithm, Circle, HistorySource, RunOptions, RunSummary,
    SerialChain, SerialTracker, Servo, SimulatedActuator, Task, TrackerConfig,
};
use zd_core::convergence::loglog_slope;
use zd_core::{ArxEstimate, PdActuator, SecondOrderModel};
use zd_kinematics::samples;

/// The Panda's stiff joints (kp/kv 4500/450) on an inertia of 0.5 kg·m².
fn stiff() -> PdActuator {
    PdActuator::new(4500.0, 450.0, 0.5)
}

/// The Panda's 5 cm circle (period 4 s) on the position task, 8 s,
/// through `plant`, with ZD-III knowing `model`.
fn run(tau: f64, model: ActuatorModel, plant: SimulatedActuator) -> zd_control::Result<RunSummary> {
    let chain: Arc<SerialChain> = Arc::new(samples::panda().unwrap());
    let config = TrackerConfig::default()
        .with_algorithm("ZD-III".parse::<Algorithm>().unwrap())
        .with_task(Task::Position)
        .with_tau(tau)
        .with_model(model);
    let mut t = SerialTracker::new(Arc::clone(&chain), config).unwrap();
    let q0 = samples::PANDA_READY;
    let start = t.tip_pose(&q0).unwrap().position;
    let circle = StartRamp::new(Circle::through(start, 0.05, 4.0).unwrap(), 0.5).unwrap();
    run_closed_loop(&mut t, &circle, &q0, RunOptions::new(8.0).with_plant(plant))
}

const TAUS: [f64; 3] = [0.005, 0.002, 0.001];

fn errors(model: ActuatorModel, plant: SimulatedActuator) -> Vec<f64> {
    TAUS.iter()
        .map(|&tau| run(tau, model.clone(), plant).unwrap().msste)
        .collect()
}

#[test]
fn told_the_actuator_zd3_keeps_its_order_through_a_second_order_servo() {
    for pd in [stiff(), stiff().with_load(-5.0)] {
        let plant = SimulatedActuator::default().with_servo(Servo::Pd(pd));
        let known = ActuatorModel::default()
            .with_history(HistorySource::Commanded)
            .with_second_order(SecondOrderModel::Known(vec![pd]));
        let e = errors(known, plant);
        let slope = loglog_slope(&TAUS, &e, 1e-14).unwrap();
        eprintln!("{plant}: known {e:?}, slope {slope:.2}");
        assert!(slope >= 3.8, "{slope} {e:?}");
        // Told nothing, the paper's law lags.
        let untold = run(1e-3, ActuatorModel::default(), plant).unwrap().msste;
        eprintln!("untold at 1 ms: {untold:e}");
        assert!(untold > 1e4 * e[2], "{untold} {}", e[2]);
    }
}

#[test]
fn identified_online_zd3_keeps_its_order_through_a_second_order_servo() {
    let pd = stiff().with_load(-5.0);
    let plant = SimulatedActuator::default().with_servo(Servo::Pd(pd));
    let identified = ActuatorModel::default()
        .with_history(HistorySource::Commanded)
        .with_second_order(SecondOrderModel::Identified(ArxEstimate::default()));
    let e = errors(identified, plant);
    let slope = loglog_slope(&TAUS, &e, 1e-14).unwrap();
    eprintln!("identified {e:?}, slope {slope:.2}");
    assert!(slope >= 3.5, "{slope} {e:?}");
}

#[test]
fn a_latency_told_is_predicted_through_the_second_order_model() {
    let pd = stiff();
    let plant = SimulatedActuator::default()
        .with_servo(Servo::Pd(pd))
        .with_latency(1);
    let known = ActuatorModel::default()
        .with_history(HistorySource::Commanded)
        .with_second_order(SecondOrderModel::Known(vec![pd]))
        .with_latency(1);
    let zd = run(1e-3, known, plant).unwrap().msste;
    let chain: Arc<SerialChain> = Arc::new(samples::panda().unwrap());
    let config = TrackerConfig::default()
        .with_algorithm(Algorithm::Newton)
        .with_task(Task::Position);
    let mut t = SerialTracker::new(chain, config).unwrap();
    let q0 = samples::PANDA_READY;
    let start = t.tip_pose(&q0).unwrap().position;
    let circle = StartRamp::new(Circle::through(start, 0.05, 4.0).unwrap(), 0.5).unwrap();
    let ni = run_closed_loop(&mut t, &circle, &q0, RunOptions::new(8.0).with_plant(plant))
        .unwrap()
        .msste;
    eprintln!("latency 1 told: ZD-III {zd:e}, NI {ni:e}");
    assert!(zd * 100.0 < ni, "{zd} {ni}");
}

#[test]
fn a_model_wrong_by_half_or_twice_or_a_latency_untold_never_runs_away_silently() {
    let plant = SimulatedActuator::default().with_servo(Servo::Pd(stiff()));
    let wrong = [
        ("inertia x2", PdActuator::new(4500.0, 450.0, 1.0), 0),
        ("inertia /2", PdActuator::new(4500.0, 450.0, 0.25), 0),
        ("kp x2", PdActuator::new(9000.0, 450.0, 0.5), 0),
        ("kp /2", PdActuator::new(2250.0, 450.0, 0.5), 0),
        ("latency untold", stiff(), 1),
    ];
    for (what, pd, latency) in wrong {
        let model = ActuatorModel::default()
            .with_history(HistorySource::Commanded)
            .with_second_order(SecondOrderModel::Known(vec![pd]));
        let r = run(1e-3, model, plant.with_latency(latency));
        match r {
            Ok(r) => {
                eprintln!("{what}: MSSTE {:e} ({})", r.msste, r.verdict);
                assert!(r.msste.is_finite() && r.msste < 1e-2, "{what}: {}", r.msste);
            }
            Err(e) => {
                eprintln!("{what}: {e}");
                assert!(e.is_divergence(), "{what}: {e}");
            }
        }
    }
}

/// Identified across a latency told: from the default initial guess (the
/// plant reaches each command: no inversion until a fit is accepted) the
/// law tracks as well as knowing the servo. From a guess of the servo's
/// time constant it inverts that first-order guess across the latency
/// until the fit is accepted, and that loop runs away: not yet
/// (docs/real-plants.md), and never silently, the watch ends it within
/// the fit's window.
#[test]
fn identified_across_a_latency_told_it_tracks_from_the_default_guess() {
    let plant = SimulatedActuator::default()
        .with_servo(Servo::Pd(stiff()))
        .with_latency(1);
    let identified = |initial_time_constant: f64| {
        ActuatorModel::default()
            .with_history(HistorySource::Commanded)
            .with_second_order(SecondOrderModel::Identified(ArxEstimate {
                initial_time_constant,
                ..ArxEstimate::default()
            }))
            .with_latency(1)
    };
    let r = run(1e-3, identified(0.0), plant).unwrap();
    eprintln!("identified, latency 1 told: {:e}", r.msste);
    assert!(r.msste < 1e-11, "{}", r.msste);
    match run(1e-3, identified(0.1), plant) {
        Err(zd_control::ControlError::AtStep { time, error, .. }) => {
            eprintln!("from the time constant's guess: {error} at {time} s");
            assert!(error.is_divergence() && time < 0.15, "{error} at {time}");
        }
        other => panic!("expected the watch to end it: {other:?}"),
    }
}
