//! `zd servo --kp … --kv … --inertia …`: a second-order position servo's
//! sampled difference equation and the loop of the law that inverts it
//! (docs/real-plants.md, "The inverting command's own pole"), per τ.

use anyhow::{anyhow, Result};
use clap::Args;
use serde::Serialize;
use zd_control::run::number_shown;
use zd_core::PdActuator;

use super::kinematics::parse_list;

/// `zd servo`.
#[derive(Args)]
pub struct ServoArgs {
    /// Stiffness k_p (N m/rad or N/m).
    #[arg(long, allow_hyphen_values = true)]
    kp: f64,
    /// Damping k_v (N m s/rad or N s/m).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    kv: f64,
    /// Inertia m (kg m^2 or kg).
    #[arg(long, allow_hyphen_values = true)]
    inertia: f64,
    /// A constant load d (N m or N).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    load: f64,
    /// Sampling gaps `t1,t2,…` (s).
    #[arg(long, default_value = "0.005,0.002,0.001,0.0005")]
    tau: String,
    /// Integrate as a simulator does: this many substeps of semi-implicit
    /// Euler per step (0: exactly, a continuous plant).
    #[arg(long, default_value_t = 0)]
    euler_substeps: u32,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// One τ's analysis.
#[derive(Serialize)]
struct Row {
    tau: f64,
    a1: f64,
    a2: f64,
    b0: f64,
    b1: f64,
    e: f64,
    steady_gain: f64,
    command_pole: f64,
    verdict: &'static str,
}

/// Runs `zd servo`.
pub fn run(a: ServoArgs) -> Result<()> {
    let pd = PdActuator::new(a.kp, a.kv, a.inertia)
        .with_load(a.load)
        .with_euler_substeps(a.euler_substeps);
    pd.check().map_err(|e| anyhow!("{e}"))?;
    let mut rows = Vec::new();
    for tau in parse_list("--tau", &a.tau)? {
        if !(tau.is_finite() && tau > 0.0) {
            anyhow::bail!("--tau: {tau} must be finite and positive");
        }
        // The library's checks: coefficients that are not numbers have no verdict.
        let sampled = pd
            .checked_arx(tau)
            .and_then(|x| Ok((x, x.inverse_verdict()?)));
        let (x, verdict) = sampled.map_err(|e| {
            anyhow!(
                "--kp {} --kv {} --inertia {} at --tau {tau}: {e}",
                number_shown(a.kp),
                number_shown(a.kv),
                number_shown(a.inertia)
            )
        })?;
        rows.push(Row {
            tau,
            a1: x.a1,
            a2: x.a2,
            b0: x.b0,
            b1: x.b1,
            e: x.e,
            steady_gain: x.steady_gain(),
            command_pole: x.command_pole(),
            verdict: verdict.description(),
        });
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    outln!(
        "PD servo kp {} kv {} inertia {} load {} ({}): x' = -a1 x - a2 x_prev + b0 c + b1 c_prev + e",
        a.kp,
        a.kv,
        a.inertia,
        a.load,
        if a.euler_substeps == 0 {
            "sampled exactly".to_string()
        } else {
            format!("{} semi-implicit Euler substeps", a.euler_substeps)
        }
    );
    outln!(
        "{:>9} {:>11} {:>11} {:>11} {:>11} {:>11} {:>8} {:>7}  inverse",
        "tau (ms)",
        "a1",
        "a2",
        "b0",
        "b1",
        "e",
        "gain",
        "pole"
    );
    for r in &rows {
        outln!(
            "{:>9} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>8.4} {:>7.3}  {}",
            r.tau * 1e3,
            r.a1,
            r.a2,
            r.b0,
            r.b1,
            r.e,
            r.steady_gain,
            r.command_pole,
            r.verdict
        );
    }
    Ok(())
}
