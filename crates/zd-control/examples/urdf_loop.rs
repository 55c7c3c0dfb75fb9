//! A 1 kHz tracking loop written by hand on an arm loaded from URDF: a
//! 10 cm circle for the tool, ZD-III on the pose task, the command for
//! `t_{k+1}` computed from the measurement at `t_k`. The arm is taken to
//! reach each command (put your robot's measured joints where `theta` is
//! read back). The loop matches the library's runner to the bit.
//!
//! `cargo run --release -p zd-control --example urdf_loop [-- robot.urdf [tip_link [q1,q2,…]]]`
//! (without arguments: the Franka Panda the crate ships, from its ready
//! pose; a URDF without start angles starts in the middle of its limits).

use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use zd_control::path::{Circle, DesiredPath};
use zd_control::{run_closed_loop, RunOptions, SerialTracker, TrackerConfig, Verdict};
use zd_kinematics::{samples, ChainSpec, SerialChain, Task};

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("urdf_loop: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (chain, theta0) = match args.first() {
        Some(file) => {
            let tip = args.get(1).map(String::as_str);
            let chain = SerialChain::from_urdf_file(file, &ChainSpec::new(None, tip))?;
            let theta0 = match args.get(2) {
                Some(list) => list
                    .split(',')
                    .map(|v| v.trim().parse::<f64>())
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(|e| format!("start angles {list:?}: {e}"))?,
                None => chain.middle_configuration(),
            };
            (chain, theta0)
        }
        None => (samples::panda()?, samples::PANDA_READY.to_vec()),
    };
    let chain = Arc::new(chain);
    let config = TrackerConfig::default()
        .with_task(Task::Pose)
        .with_tau(1e-3);
    let mut tracker = SerialTracker::new(Arc::clone(&chain), config.clone())?;

    // The circle starts at the tool; a path without orientation holds the
    // tool's orientation at the first step.
    let start = tracker.tip_pose(&theta0)?;
    let circle = Circle::through(start.position, 0.1, 10.0)?;
    let steps = 10_000;
    let (mut theta, mut next) = (theta0.clone(), vec![0.0; chain.dof()]);
    let (mut msste, mut slowest) = (0.0f64, 0.0f64);
    for k in 0..steps {
        let desired = circle.sample(k as f64 * config.law.tau);
        let begin = Instant::now();
        tracker.step(&desired, &theta, &mut next)?;
        slowest = slowest.max(begin.elapsed().as_secs_f64());
        theta.copy_from_slice(&next); // the robot reaches the command
        let (error, _) =
            tracker.task_error(&theta, &circle.sample((k + 1) as f64 * config.law.tau))?;
        if k + 1 >= steps / 2 {
            msste = msste.max(error);
        }
    }
    println!(
        "{}: {} joints, {steps} updates at 1 kHz, MSSTE {msste:.3e} m, slowest update {:.1} µs",
        chain.name(),
        chain.dof(),
        slowest * 1e6
    );

    // The library's runner on the same setup gives the same numbers.
    let mut again = SerialTracker::new(chain, config)?;
    let summary = run_closed_loop(&mut again, &circle, &theta0, RunOptions::new(10.0))?;
    println!("runner: {summary}");
    if summary.final_theta != theta || summary.msste != msste {
        return Err("the hand-written loop and the runner disagree".into());
    }
    if summary.verdict == Verdict::Failed {
        return Err(format!("did not track: {}", summary.warnings.join("; ")).into());
    }
    Ok(())
}
