//! The health watch against loops a user writes (docs/reliability.md, "The
//! health watch"): a plant that acts on each command one or two steps late,
//! or moves twice the commanded increment, under the paper's law that was
//! told nothing of it. Each is flagged within 0.1 s and ends with
//! `ControlError::Diverging` within the watch's 0.25 s of excess; no command
//! is ever further from the measurement than the stated bound (the joints'
//! ranges for the paper's law).

use std::sync::Arc;

use zd_control::{
    Algorithm, Circle, ControlError, DesiredPath, SerialTracker, Task, TrackerConfig, WatchConfig,
};
use zd_kinematics::samples;

/// What the loop's plant does with a command.
#[derive(Clone, Copy, Debug)]
enum Plant {
    /// Acts on it this many steps late.
    Late(usize),
    /// Moves twice the commanded increment.
    Double,
}

/// What a hand-written loop saw: the first unhealthy step, the step that
/// raised, and the largest gap a command had from the measurement.
struct Seen {
    flagged: Option<usize>,
    raised: Option<(usize, ControlError)>,
    widest: f64,
}

fn hand_loop(task: Task, plant: Plant, watch: WatchConfig) -> Seen {
    let chain = Arc::new(samples::panda().unwrap());
    let ranges: Vec<f64> = chain
        .joint_limits()
        .iter()
        .map(|l| l.upper.unwrap() - l.lower.unwrap())
        .collect();
    let config = TrackerConfig::default()
        .with_algorithm("ZD-III".parse::<Algorithm>().unwrap())
        .with_task(task)
        .with_tau(1e-3)
        .with_watch(watch);
    let mut t = SerialTracker::new(chain, config).unwrap();
    let mut q = samples::PANDA_READY.to_vec();
    let start = t.tip_pose(&q).unwrap().position;
    let circle = Circle::through(start, 0.05, 4.0).unwrap();
    let late = match plant {
        Plant::Late(l) => l,
        Plant::Double => 0,
    };
    let mut queue = vec![q.clone(); late];
    let mut next = vec![0.0; 7];
    let mut seen = Seen {
        flagged: None,
        raised: None,
        widest: 0.0,
    };
    for k in 0..4000 {
        match t.step(&circle.sample(k as f64 * 1e-3), &q, &mut next) {
            Ok(info) => {
                if !info.health.healthy() && seen.flagged.is_none() {
                    seen.flagged = Some(k);
                }
            }
            Err(e) => {
                seen.raised = Some((k, e));
                return seen;
            }
        }
        for ((c, x), w) in next.iter().zip(&q).zip(&ranges) {
            assert!(
                (c - x).abs() <= *w,
                "step {k}: a command {c} beyond the bound from {x}"
            );
            seen.widest = seen.widest.max((c - x).abs());
        }
        match plant {
            Plant::Late(_) => {
                queue.push(next.clone());
                q = queue.remove(0);
            }
            Plant::Double => q
                .iter_mut()
                .zip(&next)
                .for_each(|(x, c)| *x += 2.0 * (c - *x)),
        }
    }
    seen
}

#[test]
fn a_loop_that_runs_away_is_flagged_within_a_tenth_and_ends_within_the_watch_s_time() {
    for plant in [Plant::Late(1), Plant::Late(2), Plant::Double] {
        for task in [Task::Position, Task::Pose] {
            let seen = hand_loop(task, plant, WatchConfig::default());
            let flagged = seen
                .flagged
                .unwrap_or_else(|| panic!("{plant:?} {task:?}: never flagged"));
            let (raised, e) = seen
                .raised
                .unwrap_or_else(|| panic!("{plant:?} {task:?}: never raised"));
            eprintln!("{plant:?} {task:?}: flagged at {flagged} ms, raised at {raised} ms, widest gap {:.3e}: {e}", seen.widest);
            assert!(
                flagged < 100,
                "{plant:?} {task:?}: flagged at step {flagged}"
            );
            assert!(raised <= 350, "{plant:?} {task:?}: raised at step {raised}");
            assert!(matches!(e, ControlError::Diverging { .. }), "{e}");
            let ControlError::Diverging { error, .. } = e else {
                unreachable!()
            };
            assert!(error > 1e-2, "the message reports the real error: {error}");
        }
    }
}

#[test]
fn the_time_an_excess_may_last_is_the_user_s() {
    let quick = hand_loop(Task::Position, Plant::Late(2), WatchConfig::default());
    let slow = hand_loop(
        Task::Position,
        Plant::Late(2),
        WatchConfig {
            diverge_after: 1.0,
            ..WatchConfig::default()
        },
    );
    let (q, s) = (quick.raised.unwrap().0, slow.raised.unwrap().0);
    assert!(s >= q + 700, "raised at {q} and {s} ms");
}

/// A hand loop through a first-order servo closing `kp` of the gap per
/// step, measured with seeded noise of `sigma`, the law told `told`; the
/// share of its steps whose watch said the model does not match, whether
/// it noted the model inexact at the end, and the model's miss.
fn servo_loop(told: Option<f64>, kp: f64, sigma: f64) -> (f64, bool, f64) {
    let chain = Arc::new(samples::panda().unwrap());
    let mut model = zd_control::ActuatorModel::default();
    if let Some(g) = told {
        model = model.with_servo_gain(g);
    }
    let config = TrackerConfig::default()
        .with_task(Task::Position)
        .with_model(model);
    let mut t = SerialTracker::new(chain, config).unwrap();
    let mut q = samples::PANDA_READY.to_vec();
    let start = t.tip_pose(&q).unwrap().position;
    let circle = Circle::through(start, 0.05, 4.0).unwrap();
    let mut rng = zd_core::SplitMix(7);
    let (mut next, mut flagged, mut inexact) = (vec![0.0; 7], 0, false);
    let steps = 2000;
    for k in 0..steps {
        let measured: Vec<f64> = q.iter().map(|x| x + sigma * rng.next_gaussian()).collect();
        let info = t
            .step(&circle.sample(k as f64 * 1e-3), &measured, &mut next)
            .unwrap();
        flagged += usize::from(info.health.mismatch);
        inexact = info.health.inexact;
        q.iter_mut()
            .zip(&next)
            .for_each(|(x, c)| *x += kp * (c - *x));
    }
    // None (NaN here) while the watch flags a mismatch: no grade.
    let miss = t.model_miss().unwrap_or(f64::NAN);
    (flagged as f64 / steps as f64, inexact, miss)
}

#[test]
fn the_model_s_prediction_is_held_against_the_measurement() {
    // Told the servo, noise or not: the prediction holds, graded exact.
    let (flagged, inexact, miss) = servo_loop(Some(0.1), 0.1, 0.0);
    assert!(flagged == 0.0 && !inexact && miss < 1e-9, "{miss}");
    let (flagged, inexact, miss) = servo_loop(Some(0.1), 0.1, 1e-5);
    assert!(flagged == 0.0 && !inexact, "{miss}");
    // The paper's law through the servo, and a law told a servo three
    // times as fast as it is: the arm falls short of every prediction.
    for told in [None, Some(0.3)] {
        let (flagged, _, miss) = servo_loop(told, 0.1, 0.0);
        assert!(
            flagged > 0.95 && miss.is_nan(),
            "{told:?}: {flagged} {miss}"
        );
    }
    // Told 0.12 for 0.1: under the mismatch's threshold (the arm does 83 %
    // of each predicted step), but graded and noted inexact.
    let (flagged, inexact, miss) = servo_loop(Some(0.12), 0.1, 0.0);
    assert!(flagged == 0.0 && inexact && miss > 1e-3, "{miss}");
}
