//! `zd stewart ik --pose …` and `zd stewart fk --legs …`: the platform's
//! kinematics, for people checking their hardware.

use std::path::PathBuf;

use anyhow::{anyhow, Result};
use clap::{Args, Subcommand};
use serde::Serialize;
use zd_kinematics::stewart::{PlatformPose, StewartData, StewartGeometry};

use super::kinematics::parse_list;
use zd_scenario::scenario::load_geometry;

/// `zd stewart …`
#[derive(Subcommand)]
pub enum StewartCommand {
    /// Leg lengths of a pose (closed form).
    Ik(IkArgs),
    /// The pose of six leg lengths (Newton's method).
    Fk(FkArgs),
}

/// Options both commands share.
#[derive(Args)]
pub struct Common {
    /// A geometry file (TOML: base_anchors, platform_anchors, leg_limits);
    /// default: the geometry of Example 2.
    #[arg(long)]
    geometry: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// `zd stewart ik`.
#[derive(Args)]
pub struct IkArgs {
    /// `x,y,z` or `x,y,z,roll,pitch,yaw` (m, rad).
    #[arg(long, allow_hyphen_values = true)]
    pose: String,
    #[command(flatten)]
    common: Common,
}

/// `zd stewart fk`.
#[derive(Args)]
pub struct FkArgs {
    /// Six leg lengths `l1,…,l6` (m).
    #[arg(long, allow_hyphen_values = true)]
    legs: String,
    /// Initial guess `x,y,z[,roll,pitch,yaw]` (default: the home pose 0,0,1).
    #[arg(long, allow_hyphen_values = true)]
    guess: Option<String>,
    #[command(flatten)]
    common: Common,
}

#[derive(Serialize)]
struct Output {
    legs: [f64; 6],
    position: [f64; 3],
    rotation: [[f64; 3]; 3],
    iterations: usize,
    residual: f64,
    smallest_singular_value: f64,
}

fn geometry(common: &Common) -> Result<StewartGeometry> {
    match &common.geometry {
        Some(file) => Ok(load_geometry(file)?),
        None => Ok(StewartGeometry::default()),
    }
}

fn pose(flag: &str, text: &str) -> Result<PlatformPose> {
    let v = parse_list(flag, text)?;
    PlatformPose::from_values(&v).map_err(|e| anyhow!("{flag}: {e}"))
}

/// Runs `zd stewart`.
pub fn run(cmd: StewartCommand) -> Result<()> {
    let mut data = StewartData::default();
    let (out, json) = match cmd {
        StewartCommand::Ik(a) => {
            let g = geometry(&a.common)?;
            let p = pose("--pose", &a.pose)?;
            g.ik_jacobian(&p, &mut data)?;
            (report(&p, &data, 0, 0.0), a.common.json)
        }
        StewartCommand::Fk(a) => {
            let g = geometry(&a.common)?;
            let legs = parse_list("--legs", &a.legs)?;
            let legs: [f64; 6] = legs
                .as_slice()
                .try_into()
                .map_err(|_| anyhow!("--legs: needs 6 values, got {}", legs.len()))?;
            let guess = match &a.guess {
                Some(t) => pose("--guess", t)?,
                None => PlatformPose::home(),
            };
            let (p, rep) = g.forward_kinematics(&legs, &guess, &mut data)?;
            g.ik_jacobian(&p, &mut data)?;
            (
                report(&p, &data, rep.iterations, rep.residual),
                a.common.json,
            )
        }
    };
    if json {
        outln!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let l: Vec<String> = out.legs.iter().map(|v| format!("{v:.6}")).collect();
    outln!("legs      [{}] m", l.join(", "));
    outln!(
        "position  [{:.6}, {:.6}, {:.6}] m",
        out.position[0],
        out.position[1],
        out.position[2]
    );
    for (i, row) in out.rotation.iter().enumerate() {
        let label = if i == 0 { "rotation" } else { "" };
        outln!(
            "{label:<9} [{:>9.6}, {:>9.6}, {:>9.6}]",
            row[0],
            row[1],
            row[2]
        );
    }
    outln!(
        "iterations {} (residual {:.2e} m)",
        out.iterations,
        out.residual
    );
    outln!(
        "conditioning: smallest singular value of the IK Jacobian {:.6}",
        out.smallest_singular_value
    );
    Ok(())
}

fn report(p: &PlatformPose, data: &StewartData, iterations: usize, residual: f64) -> Output {
    let r = &p.rotation;
    Output {
        legs: *data.legs(),
        position: [p.position.x, p.position.y, p.position.z],
        rotation: [0, 1, 2].map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]),
        iterations,
        residual,
        smallest_singular_value: data.smallest_singular_value(),
    }
}
