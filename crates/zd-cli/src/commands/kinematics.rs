//! `zd kinematics --urdf FILE [--base LINK] [--tip LINK] [--q v1,…] [--json]`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use serde::Serialize;
use zd_kinematics::{ChainSpec, SerialChain};

/// Arguments of `zd kinematics`.
#[derive(Args)]
pub struct KinematicsArgs {
    /// The URDF file.
    #[arg(long)]
    urdf: PathBuf,
    /// Base link (default: the URDF's root link).
    #[arg(long)]
    base: Option<String>,
    /// Tip link (default: the only leaf below the base).
    #[arg(long)]
    tip: Option<String>,
    /// Joint values, one per actuated joint, comma-separated (rad or m).
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Loads the chain named by `--urdf`, `--base`, `--tip`.
pub fn load_chain(
    urdf: &std::path::Path,
    base: Option<&str>,
    tip: Option<&str>,
) -> Result<SerialChain> {
    // A file error names the file itself; the others are given its name.
    SerialChain::from_urdf_file(urdf, &ChainSpec::new(base, tip)).map_err(|e| match e {
        zd_kinematics::KinematicsError::File(_) => anyhow::Error::new(e),
        other => anyhow::Error::new(other).context(format!("{}", urdf.display())),
    })
}

/// Parses `v1,v2,…` into numbers, naming the bad entry.
pub fn parse_list(flag: &str, text: &str) -> Result<Vec<f64>> {
    text.split(',')
        .enumerate()
        .map(|(i, v)| {
            let v = v.trim();
            let x: f64 = v
                .parse()
                .map_err(|_| anyhow::anyhow!("{flag}: entry {} ({v:?}) is not a number", i + 1))?;
            anyhow::ensure!(x.is_finite(), "{flag}: entry {} ({v}) is not finite", i + 1);
            Ok(x)
        })
        .collect()
}

#[derive(Serialize)]
struct JointInfo {
    name: String,
    #[serde(rename = "type")]
    kind: &'static str,
    axis: [f64; 3],
    lower: Option<f64>,
    upper: Option<f64>,
    velocity: Option<f64>,
    mimics: Option<String>,
    /// Whether `--q` takes a value for it (a mimic joint follows another).
    actuated: bool,
}

#[derive(Serialize)]
struct Description {
    robot: String,
    base: String,
    tip: String,
    dof: usize,
    /// The joints `--q` takes values for, in its order.
    actuated: Vec<String>,
    joints: Vec<JointInfo>,
}

#[derive(Serialize)]
struct Evaluation {
    joints: Vec<String>,
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    jacobian: Vec<Vec<f64>>,
}

/// Runs `zd kinematics`.
pub fn run(args: KinematicsArgs) -> Result<()> {
    let chain = load_chain(&args.urdf, args.base.as_deref(), args.tip.as_deref())?;
    for w in chain.warnings() {
        eprintln!("warning: {w}");
    }
    match &args.q {
        None => describe(&chain, args.json),
        Some(q) => {
            let q = parse_list("--q", q)?;
            anyhow::ensure!(
                q.len() == chain.dof(),
                "--q has {} values but the chain from {:?} to {:?} has {} actuated joints ({})",
                q.len(),
                chain.base_link(),
                chain.tip_link(),
                chain.dof(),
                chain.joint_names().join(", ")
            );
            if let Err(e) = chain.check_limits(&q) {
                eprintln!("warning: --q: {e}");
            }
            evaluate(&chain, &q, args.json)
        }
    }
}

fn describe(chain: &SerialChain, json: bool) -> Result<()> {
    let actuated: Vec<String> = chain.joint_names().iter().map(|s| s.to_string()).collect();
    let joints: Vec<JointInfo> = chain
        .joints()
        .iter()
        .map(|j| JointInfo {
            name: j.name.clone(),
            kind: j.kind.name(),
            axis: [j.axis.x, j.axis.y, j.axis.z],
            lower: j.limits.lower,
            upper: j.limits.upper,
            velocity: j.limits.velocity,
            mimics: j.mimics.clone(),
            actuated: actuated.contains(&j.name),
        })
        .collect();
    let d = Description {
        robot: chain.name().to_string(),
        base: chain.base_link().to_string(),
        tip: chain.tip_link().to_string(),
        dof: chain.dof(),
        actuated,
        joints,
    };
    if json {
        outln!("{}", serde_json::to_string_pretty(&d)?);
        return Ok(());
    }
    outln!(
        "robot {:?}: chain {} -> {}, {} actuated joints",
        d.robot,
        d.base,
        d.tip,
        d.dof
    );
    outln!(
        "{:>3}  {:<24} {:<10} {:<26} {:<24} {:>8}",
        "#",
        "joint",
        "type",
        "axis",
        "limits",
        "velocity"
    );
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.4}"));
    // `#` counts the actuated joints, in --q's order; a mimic joint has none.
    let mut index = 0;
    for j in &d.joints {
        let number = if j.actuated {
            index += 1;
            index.to_string()
        } else {
            "-".to_string()
        };
        let limits = if j.lower.is_none() && j.upper.is_none() {
            "none".to_string()
        } else {
            format!("[{}, {}]", opt(j.lower), opt(j.upper))
        };
        let mut kind = j.kind.to_string();
        if let Some(m) = &j.mimics {
            kind = format!("{kind} (mimics {m})");
        }
        outln!(
            "{:>3}  {:<24} {:<10} [{:>7.4}, {:>7.4}, {:>7.4}] {:<24} {:>8}",
            number,
            j.name,
            kind,
            j.axis[0],
            j.axis[1],
            j.axis[2],
            limits,
            opt(j.velocity)
        );
    }
    Ok(())
}

fn evaluate(chain: &SerialChain, q: &[f64], json: bool) -> Result<()> {
    let mut data = chain.data();
    chain.compute_jacobian(&mut data, q)?;
    let p = data.tip_position();
    let r = data.tip_rotation();
    let n = chain.dof();
    let e = Evaluation {
        joints: chain.joint_names().iter().map(|s| s.to_string()).collect(),
        position: [p.x, p.y, p.z],
        rotation: [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]),
        jacobian: (0..6)
            .map(|row| data.jacobian()[row * n..(row + 1) * n].to_vec())
            .collect(),
    };
    if json {
        outln!("{}", serde_json::to_string_pretty(&e)?);
        return Ok(());
    }
    outln!("tip {:?} at q = {:?}", chain.tip_link(), q);
    outln!("position  [{:>10.6}, {:>10.6}, {:>10.6}]", p.x, p.y, p.z);
    for (i, row) in e.rotation.iter().enumerate() {
        let label = if i == 0 { "rotation" } else { "" };
        outln!(
            "{label:<9} [{:>10.6}, {:>10.6}, {:>10.6}]",
            row[0],
            row[1],
            row[2]
        );
    }
    outln!("jacobian (6 x {n}, base frame at the tip, linear rows first)");
    for (i, row) in e.jacobian.iter().enumerate() {
        let label = ["vx", "vy", "vz", "wx", "wy", "wz"][i];
        let cells: Vec<String> = row.iter().map(|v| format!("{v:>9.5}")).collect();
        outln!("  {label}  {}", cells.join(" "));
    }
    Ok(())
}
