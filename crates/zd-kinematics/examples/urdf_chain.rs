//! A chain from any URDF: its joints and limits, the tip pose and the
//! geometric Jacobian at a configuration, without allocation after setup.
//!
//! `cargo run -p zd-kinematics --example urdf_chain [-- robot.urdf [tip_link]]`
//! (without arguments: the Franka Panda the crate ships).

use std::process::ExitCode;

use zd_kinematics::{samples, ChainSpec, SerialChain, Task};

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("urdf_chain: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let chain = match args.first() {
        Some(file) => SerialChain::from_urdf_file(
            file,
            &ChainSpec::new(None, args.get(1).map(String::as_str)),
        )?,
        None => samples::panda()?,
    };
    println!("{}: {} actuated joints", chain.name(), chain.dof());
    for joint in chain.actuated_joints() {
        let (lo, hi) = joint.limits.bounds();
        println!("  {:<24} [{lo:+.4}, {hi:+.4}]", joint.name);
    }
    for warning in chain.warnings() {
        println!("  warning: {warning}");
    }
    let q = chain.middle_configuration();
    let mut data = chain.data(); // the workspace: allocated once
    chain.compute_jacobian(&mut data, &q)?;
    let p = data.tip_position();
    println!(
        "tip at the middle of the limits: [{:.4}, {:.4}, {:.4}] m",
        p.x, p.y, p.z
    );
    let j = data.task_jacobian(Task::Position);
    let n = chain.dof();
    println!("position rows of the Jacobian (3 × {n}):");
    for row in j.chunks(n) {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:+.3}")).collect();
        println!("  {}", cells.join(" "));
    }
    Ok(())
}
