//! The checks of `cargo xtask verify-order`: convergence orders measured
//! from runs (docs/tracking.md, docs/formulas.md), as a report of tables and
//! a JSON document (also `zd.verify_order()` in Python).
//!
//! Each check is a series of errors over a τ grid with the order its theory
//! predicts; the least-squares slope of log error against log τ must lie
//! within [`TOLERANCE`] of it. Values below [`ROUNDING_FLOOR`] are reported
//! and left out of the fit; a non-finite value fails the check.

use std::fmt::Write as _;

use anyhow::{Context, Result};
use serde_json::{json, Map, Value};
use zd_control::{
    example1, example2, ActuatorModel, Algorithm, Derivative, ServoEstimate, SimulatedActuator,
};
use zd_core::convergence::{cubic_steady_state_error, derivative_error, loglog_slope};
use zd_core::{SolverConfig, CATALOGUE};

/// Largest allowed distance between a fitted slope and its theory.
pub const TOLERANCE: f64 = 0.15;

/// Errors below this are at rounding level: shown, not fitted.
pub const ROUNDING_FLOOR: f64 = 1e-13;

/// One measured series: errors over τ and the order theory predicts.
#[derive(Clone, Debug)]
pub struct SlopeSeries {
    /// Algorithm or formula name.
    pub name: String,
    /// Predicted slope.
    pub expected: f64,
    /// Step sizes (s).
    pub taus: Vec<f64>,
    /// Measured errors, one per τ.
    pub errors: Vec<f64>,
    /// Fitted slope over the τ ≤ `fit_max_tau` values above the floor.
    pub slope: Option<f64>,
    /// Largest τ included in the fit.
    pub fit_max_tau: f64,
    /// Average computing time per update (ns), one per τ, for tracking runs.
    pub actpu_ns: Option<Vec<f64>>,
}

impl SlopeSeries {
    fn new(name: &str, expected: f64, taus: &[f64], errors: Vec<f64>, fit_max_tau: f64) -> Self {
        let (t, e): (Vec<f64>, Vec<f64>) = taus
            .iter()
            .zip(&errors)
            .filter(|(t, _)| **t <= fit_max_tau * (1.0 + 1e-9))
            .map(|(t, e)| (*t, *e))
            .unzip();
        Self {
            name: name.to_string(),
            expected,
            taus: taus.to_vec(),
            slope: loglog_slope(&t, &e, ROUNDING_FLOOR),
            errors,
            fit_max_tau,
            actpu_ns: None,
        }
    }

    /// Whether every value is finite and the slope is within tolerance.
    pub fn passes(&self) -> bool {
        self.errors.iter().all(|e| e.is_finite())
            && self
                .slope
                .is_some_and(|s| (s - self.expected).abs() <= TOLERANCE)
    }

    fn to_json(&self, error_key: &str) -> Value {
        let mut v = json!({
            "taus": self.taus,
            error_key: self.errors,
            "slope": self.slope,
            "expected_slope": self.expected,
            "fit_max_tau": self.fit_max_tau,
            "pass": self.passes(),
        });
        if let Some(a) = &self.actpu_ns {
            v["actpu_ns"] = json!(a);
        }
        v
    }
}

/// A titled group of series sharing one τ grid.
#[derive(Clone, Debug)]
pub struct Section {
    /// Heading printed above the table.
    pub title: String,
    /// JSON path of the section, e.g. `["solver", "derivative_known"]`.
    pub key: Vec<String>,
    /// Name of the error column in JSON (`"errors"`, `"msste"`).
    pub error_key: &'static str,
    /// The series.
    pub series: Vec<SlopeSeries>,
}

/// Everything verify-order measured.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// Sections in print order.
    pub sections: Vec<Section>,
}

impl Report {
    /// Whether every series passes.
    pub fn passes(&self) -> bool {
        self.sections
            .iter()
            .all(|s| s.series.iter().all(SlopeSeries::passes))
    }

    /// The tables for a person.
    pub fn text(&self) -> String {
        let mut out = String::new();
        for section in &self.sections {
            let _ = writeln!(out, "\n{}", section.title);
            let Some(first) = section.series.first() else {
                continue;
            };
            let series = &section.series;
            let names = || series.iter().map(|s| format!("{:>13}", s.name));
            row(&mut out, "tau (ms)", names());
            for (i, tau) in first.taus.iter().enumerate() {
                row(
                    &mut out,
                    &trim_float(tau * 1e3),
                    series.iter().map(|s| {
                        let e = s.errors[i];
                        let mark = if e < ROUNDING_FLOOR { "*" } else { " " };
                        format!("{e:>12.3e}{mark}")
                    }),
                );
            }
            let slope = |s: &SlopeSeries| {
                s.slope
                    .map_or(format!("{:>13}", "n/a"), |v| format!("{v:>13.3}"))
            };
            row(&mut out, "slope", series.iter().map(slope));
            row(
                &mut out,
                "theory",
                series.iter().map(|s| format!("{:>13}", s.expected)),
            );
            let verdict =
                |s: &SlopeSeries| format!("{:>13}", if s.passes() { "pass" } else { "FAIL" });
            row(&mut out, "verdict", series.iter().map(verdict));
            let _ = writeln!(
                out,
                "  (slopes fitted over tau <= {} ms; * = below {:.0e}, at rounding level, not fitted)",
                trim_float(first.fit_max_tau * 1e3),
                ROUNDING_FLOOR
            );
            if series.iter().all(|s| s.actpu_ns.is_some()) {
                row(&mut out, "ACTPU(us)", names());
                for (i, tau) in first.taus.iter().enumerate() {
                    let cells = series.iter().map(|s| {
                        let a = s.actpu_ns.as_ref().map_or(f64::NAN, |a| a[i]);
                        format!("{:>13.4}", a * 1e-3)
                    });
                    row(&mut out, &trim_float(tau * 1e3), cells);
                }
            }
        }
        out
    }

    /// The nested JSON document.
    pub fn to_json(&self) -> Value {
        let mut root = Value::Object(Map::new());
        for section in &self.sections {
            let mut node = &mut root;
            for k in &section.key {
                node = node
                    .as_object_mut()
                    .expect("sections nest objects")
                    .entry(k.clone())
                    .or_insert_with(|| Value::Object(Map::new()));
            }
            for s in &section.series {
                node.as_object_mut()
                    .expect("sections nest objects")
                    .insert(s.name.clone(), s.to_json(section.error_key));
            }
        }
        root["tolerance"] = json!(TOLERANCE);
        root["rounding_floor"] = json!(ROUNDING_FLOOR);
        root["pass"] = json!(self.passes());
        root
    }
}

/// One table row: a right-aligned label, then each cell after a space.
fn row(out: &mut String, label: &str, cells: impl Iterator<Item = String>) {
    let _ = write!(out, "{label:>10}");
    for c in cells {
        let _ = write!(out, " {c}");
    }
    let _ = writeln!(out);
}

fn trim_float(v: f64) -> String {
    let s = format!("{v:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Derivative precision of every catalogue formula (slope p).
fn formula_section(quick: bool) -> Section {
    let taus: &[f64] = if quick {
        &[0.04, 0.02, 0.01]
    } else {
        &[0.04, 0.02, 0.01, 0.005, 0.0025]
    };
    // Two smooth functions with known derivatives; the error is the larger.
    let x1 = |t: f64| t.sin() + (0.5 * t).exp();
    let d1 = |t: f64| t.cos() + 0.5 * (0.5 * t).exp();
    let x2 = |t: f64| (2.0 * t).cos();
    let d2 = |t: f64| -2.0 * (2.0 * t).sin();
    let series = CATALOGUE
        .iter()
        .map(|e| {
            let f = e.formula();
            let errors = taus
                .iter()
                .map(|&tau| {
                    derivative_error(&f, x1, d1, 1.0, tau)
                        .max(derivative_error(&f, x2, d2, 0.4, tau))
                })
                .collect();
            SlopeSeries::new(e.name, f.order() as f64, taus, errors, 0.04)
        })
        .collect();
    Section {
        title: "Derivative precision of each formula: |sum a_i x(t+s_i tau)/tau - x'(t)| (theory: slope p)".into(),
        key: vec!["formulas".into()],
        error_key: "errors",
        series,
    }
}

/// The generic ZD solver on the cubic test problem (slope p + 1).
fn solver_section(mode: Derivative, quick: bool) -> Result<Section> {
    let taus: &[f64] = if quick {
        &[0.04, 0.02, 0.01]
    } else {
        &[0.04, 0.02, 0.01, 0.005]
    };
    let mut series = Vec::new();
    for e in CATALOGUE {
        let f = e.formula();
        let mut errors = Vec::new();
        for &tau in taus {
            let mut config = SolverConfig::new(tau, 0.1);
            config.derivative = mode;
            errors.push(
                cubic_steady_state_error(f, config, 20.0)
                    .with_context(|| format!("{} at tau = {tau}", e.algorithm))?,
            );
        }
        series.push(SlopeSeries::new(
            e.algorithm,
            f.order() as f64 + 1.0,
            taus,
            errors,
            0.04,
        ));
    }
    let (label, key) = match mode {
        Derivative::Known => ("known", "derivative_known"),
        Derivative::Estimated => ("unknown (backward differences)", "derivative_unknown"),
    };
    Ok(Section {
        title: format!("ZD solver on f(x,t) = (x-x*) + 0.1(x-x*)^3, h = 0.1, T = 20 s, f_t {label}: steady-state error (theory: slope p+1)"),
        key: vec!["solver".into(), key.into()],
        error_key: "errors",
        series,
    })
}

/// Which example a section runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Example {
    One,
    Two,
}

/// The τ grid of an example section: `full`, or three coarse values.
fn grid(quick: bool, full: &[f64]) -> Vec<f64> {
    if quick {
        vec![0.01, 0.005, 0.0025]
    } else {
        full.to_vec()
    }
}

/// Example 1 or Example 2 (docs/tracking.md): MSSTE and ACTPU over the τ
/// grid, slopes over τ ≤ 10 ms.
fn example_section(
    example: Example,
    derivative: Derivative,
    quick: bool,
    progress: Tick<'_>,
) -> Result<Section> {
    let taus = grid(quick, &example1::TAUS);
    series_section(
        example,
        derivative,
        example_names(derivative),
        &taus,
        "",
        progress,
    )
}

/// The laws of an example section. NI and DIK read no derivative, so they
/// run once, under "known".
fn example_names(derivative: Derivative) -> &'static [&'static str] {
    match derivative {
        Derivative::Known => &["NI", "DIK", "ZD-I", "ZD-II", "ZD-III"],
        Derivative::Estimated => &["ZD-I", "ZD-II", "ZD-III"],
    }
}

/// ZD-IV (the designed 8-instant O(τ⁴) formula): its O(τ⁵) errors reach
/// rounding level near τ = 1 ms, so it is fitted on its own grid.
fn zd4_section(
    example: Example,
    derivative: Derivative,
    quick: bool,
    progress: Tick<'_>,
) -> Result<Section> {
    let taus = grid(quick, &ZD4_TAUS);
    series_section(
        example,
        derivative,
        &["ZD-IV"],
        &taus,
        " - ZD-IV (formula zd-o4-8, O(tau^4)) on a grid above rounding level",
        progress,
    )
}

/// The τ grid of ZD-IV (s): every MSSTE on it stays above 1e-13 m.
pub const ZD4_TAUS: [f64; 4] = [0.01, 0.005, 0.0025, 0.002];

fn series_section(
    example: Example,
    derivative: Derivative,
    names: &[&str],
    taus: &[f64],
    suffix: &str,
    progress: Tick<'_>,
) -> Result<Section> {
    let taus = taus.to_vec();
    let label = match example {
        Example::One => "example1",
        Example::Two => "example2",
    };
    let mut series = Vec::new();
    for name in names {
        let algorithm = name.parse::<Algorithm>().context("catalogue algorithm")?;
        let (mut msste, mut actpu) = (Vec::new(), Vec::new());
        for &tau in &taus {
            let r = match example {
                Example::One => example1::run(algorithm, derivative, tau),
                Example::Two => example2::run(algorithm, derivative, tau),
            }
            .with_context(|| format!("{label}, {name}, tau = {tau}"))?;
            msste.push(r.msste);
            actpu.push(r.timing.mean_ns);
            if progress(&format!("{label} {name} tau={}ms", trim_float(tau * 1e3))) {
                anyhow::bail!("interrupted");
            }
        }
        let expected = algorithm.expected_order() as f64;
        let mut s = SlopeSeries::new(name, expected, &taus, msste, 0.01);
        s.actpu_ns = Some(actpu);
        series.push(s);
    }
    let (mode, key) = match derivative {
        Derivative::Known => ("known", "derivative_known"),
        Derivative::Estimated => (
            "unknown (backward differences of order p)",
            "derivative_unknown",
        ),
    };
    let title = match example {
        Example::One => format!(
            "Example 1: planar 5-link arm, four-leaf clover, h = {}, T = {} s",
            example1::H,
            example1::DURATION
        ),
        Example::Two => format!(
            "Example 2: Stewart platform, cylinder rose, two laps from home, h = {}, T = {:.2} s",
            example2::H,
            example2::duration()
        ),
    };
    Ok(Section {
        title: format!("{title}, derivative {mode}{suffix}: MSSTE (m)"),
        key: vec!["examples".into(), label.into(), key.into()],
        error_key: "msste",
        series,
    })
}

/// What the law is told of the servo plant in [`servo_section`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Told {
    /// Nothing: the paper's law, which lags.
    Nothing,
    /// The servo's gain.
    Gain,
    /// To identify the gain online.
    Estimate,
    /// Nothing, through the second-order servo [`second_order_servo`].
    SecondNothing,
    /// The second-order servo's parameters.
    SecondKnown,
    /// To identify the second-order servo online.
    SecondIdentified,
}

/// The second-order servo of the real-plant checks: a PD loop of stiffness
/// 4500 and damping 450 on an inertia of 0.5 per joint (close to the
/// Panda's shoulder joints in MuJoCo Menagerie), with a load of −2 (an
/// uncompensated sag).
pub fn second_order_servo() -> zd_core::PdActuator {
    zd_core::PdActuator::new(4500.0, 450.0, 0.5).with_load(-2.0)
}

impl Told {
    /// The plant and what the law is told of it.
    fn plant_and_model(self) -> (SimulatedActuator, ActuatorModel) {
        let first = SimulatedActuator::default().with_servo_gain(SERVO_GAIN);
        let pd = second_order_servo();
        let second = SimulatedActuator::default().with_servo(zd_control::Servo::Pd(pd));
        let commanded = ActuatorModel::default().with_history(zd_core::HistorySource::Commanded);
        match self {
            Told::Nothing => (first, ActuatorModel::default()),
            Told::Gain => (first, ActuatorModel::default().with_servo_gain(SERVO_GAIN)),
            Told::Estimate => (
                first,
                ActuatorModel::default().with_estimated_servo_gain(ServoEstimate::default()),
            ),
            Told::SecondNothing => (second, ActuatorModel::default()),
            Told::SecondKnown => (
                second,
                commanded.with_second_order(zd_core::SecondOrderModel::Known(vec![pd])),
            ),
            Told::SecondIdentified => (
                second,
                commanded.with_second_order(zd_core::SecondOrderModel::Identified(
                    zd_core::ArxEstimate::default(),
                )),
            ),
        }
    }

    /// The section's title and its JSON keys.
    fn title_and_key(self) -> (String, [&'static str; 2]) {
        let first = format!("a first-order servo closing {SERVO_GAIN} of the gap per step");
        let pd = second_order_servo();
        let second = format!(
            "a second-order servo (kp {}, kv {}, inertia {}, load {})",
            pd.kp, pd.kv, pd.inertia, pd.load
        );
        let untold = "the paper's law (told nothing): every law lags, O(tau)";
        let (servo, what, key) = match self {
            Told::Nothing => (first, untold, ["example1_servo", "untold"]),
            Told::Gain => (
                first,
                "the law told the servo gain",
                ["example1_servo", "gain_known"],
            ),
            Told::Estimate => (
                first,
                "the law estimating the servo gain online",
                ["example1_servo", "gain_estimated"],
            ),
            Told::SecondNothing => (
                second,
                "the paper's law (told nothing): every law lags by the servo's time, O(1)",
                ["example1_second_order", "untold"],
            ),
            Told::SecondKnown => (
                second,
                "the law told the actuator's parameters, commanded history",
                ["example1_second_order", "model_known"],
            ),
            Told::SecondIdentified => (
                second,
                "the law identifying the actuator online, commanded history, tau >= 1 ms",
                ["example1_second_order", "model_identified"],
            ),
        };
        (
            format!("Example 1 through {servo}, derivative known, {what}: MSSTE (m)"),
            key,
        )
    }

    /// Whether the law is told nothing (it then lags at order 1).
    fn untold(self) -> bool {
        matches!(self, Told::Nothing | Told::SecondNothing)
    }
}

/// Every servo section, in the report's order.
const TOLD: [Told; 6] = [
    Told::Nothing,
    Told::Gain,
    Told::Estimate,
    Told::SecondNothing,
    Told::SecondKnown,
    Told::SecondIdentified,
];

/// The servo gain of the real-plant checks' plant: the fraction of the gap
/// closed per step (pybullet's position control at its default gains).
pub const SERVO_GAIN: f64 = 0.1;

/// The laws of a servo section.
const SERVO_NAMES: [&str; 4] = ["NI", "ZD-I", "ZD-II", "ZD-III"];

/// The τ grid of a servo section. The untold lag is fitted over τ ≤ 1 ms
/// ([`servo_section`]), which the quick grid does not reach: it takes the
/// two finest instead.
fn servo_grid(told: Told, quick: bool) -> Vec<f64> {
    if quick && told.untold() {
        vec![0.001, 0.0005]
    } else if told == Told::SecondIdentified {
        // Below 1 ms the fit of smooth closed-loop data is ill-conditioned
        // (docs/real-plants.md, "Not yet"): the table stops at 1 ms.
        let mut taus = grid(quick, &example1::TAUS);
        taus.retain(|&t| t >= 0.001);
        taus
    } else {
        grid(quick, &example1::TAUS)
    }
}

/// Example 1 through a first-order servo (docs/real-plants.md): told the
/// servo, or left to estimate it, every law keeps its order; told nothing,
/// every law lags by `O(τ)`. The ideal-plant tables above are untouched.
fn servo_section(told: Told, quick: bool, progress: Tick<'_>) -> Result<Section> {
    let taus = servo_grid(told, quick);
    let (plant, model) = told.plant_and_model();
    let mut series = Vec::new();
    for name in SERVO_NAMES {
        let algorithm = name.parse::<Algorithm>().context("catalogue algorithm")?;
        let mut msste = Vec::new();
        for &tau in &taus {
            let r = example1::run_on(algorithm, Derivative::Known, tau, model.clone(), plant)
                .with_context(|| format!("example1 through a servo, {name}, tau = {tau}"))?;
            msste.push(r.msste);
            if progress(&format!("servo {name} tau={}ms", trim_float(tau * 1e3))) {
                anyhow::bail!("interrupted");
            }
        }
        // Told nothing, the lag is a sizeable part of the clover above
        // 1 ms (0.3 m for ZD-I at 10 ms), beyond the linear lag law.
        // Told nothing of a second-order servo, every law lags by the
        // servo's own time, kv/kp = 0.1 s, whatever τ: order 0.
        let (expected, fit_max_tau) = if told == Told::SecondNothing {
            (0.0, 0.001)
        } else if told.untold() {
            (1.0, 0.001)
        } else {
            (algorithm.expected_order() as f64, 0.01)
        };
        series.push(SlopeSeries::new(name, expected, &taus, msste, fit_max_tau));
    }
    let (title, [table, key]) = told.title_and_key();
    Ok(Section {
        title,
        key: vec!["real_plant".into(), table.into(), key.into()],
        error_key: "msste",
        series,
    })
}

/// How many tracking runs [`run`] reports to its `progress` callback: the
/// sections' laws times their τ grids.
pub fn runs(quick: bool) -> usize {
    let examples = 2; // Example 1 and Example 2
    let example_runs: usize = [Derivative::Known, Derivative::Estimated]
        .into_iter()
        .map(|d| {
            let main = example_names(d).len() * grid(quick, &example1::TAUS).len();
            examples * (main + grid(quick, &ZD4_TAUS).len())
        })
        .sum();
    let servo_runs: usize = TOLD
        .into_iter()
        .map(|told| SERVO_NAMES.len() * servo_grid(told, quick).len())
        .sum();
    example_runs + servo_runs
}

/// Called after each tracking run with what it ran; `true` stops the
/// checks there (a user's interrupt), and [`run`] returns an error.
pub type Tick<'a> = &'a dyn Fn(&str) -> bool;

/// Runs every check, on the coarser grid of the test suite when `quick`.
///
/// # Errors
/// A run that ended in an error (which no shipped check does).
pub fn run(quick: bool, progress: Tick<'_>) -> Result<Report> {
    Ok(Report {
        sections: vec![
            formula_section(quick),
            solver_section(Derivative::Known, quick)?,
            solver_section(Derivative::Estimated, quick)?,
            example_section(Example::One, Derivative::Known, quick, progress)?,
            example_section(Example::One, Derivative::Estimated, quick, progress)?,
            example_section(Example::Two, Derivative::Known, quick, progress)?,
            example_section(Example::Two, Derivative::Estimated, quick, progress)?,
            zd4_section(Example::One, Derivative::Known, quick, progress)?,
            zd4_section(Example::One, Derivative::Estimated, quick, progress)?,
            zd4_section(Example::Two, Derivative::Known, quick, progress)?,
            zd4_section(Example::Two, Derivative::Estimated, quick, progress)?,
        ]
        .into_iter()
        .chain(
            TOLD.iter()
                .map(|&told| servo_section(told, quick, progress))
                .collect::<Result<Vec<_>>>()?,
        )
        .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quick_verify_order_passes() {
        let ticks = std::cell::Cell::new(0);
        let report = run(true, &|_| {
            ticks.set(ticks.get() + 1);
            false
        })
        .unwrap();
        assert!(report.passes(), "{}", report.text());
        assert_eq!(ticks.get(), runs(true), "runs() counts what run() reports");
        let j = report.to_json();
        let s = j["solver"]["derivative_known"]["ZD-III"]["slope"]
            .as_f64()
            .unwrap();
        assert!((s - 4.0).abs() < TOLERANCE);
        assert_eq!(j["formulas"]["lzlm-2018"]["expected_slope"], 3.0);
        for example in ["example1", "example2"] {
            let ex = &j["examples"][example];
            for (mode, names) in [
                (
                    "derivative_known",
                    &["NI", "DIK", "ZD-I", "ZD-II", "ZD-III", "ZD-IV"][..],
                ),
                (
                    "derivative_unknown",
                    &["ZD-I", "ZD-II", "ZD-III", "ZD-IV"][..],
                ),
            ] {
                for name in names {
                    let s = &ex[mode][*name];
                    assert_eq!(s["taus"].as_array().unwrap().len(), 3, "{mode} {name}");
                    assert_eq!(s["msste"].as_array().unwrap().len(), 3);
                    assert!(s["actpu_ns"][0].as_f64().unwrap() > 0.0);
                    assert!(s["slope"].as_f64().is_some());
                }
            }
            assert!(ex["derivative_unknown"]["NI"].is_null());
            let dik = ex["derivative_known"]["DIK"]["slope"].as_f64().unwrap();
            assert!((dik - 2.0).abs() < TOLERANCE, "{example} DIK slope {dik}");
        }
        // Through the servo: told it (or estimating it) ZD-III keeps order
        // 4; told nothing, it lags at order 1.
        let servo = &j["real_plant"]["example1_servo"];
        for (key, expected) in [
            ("gain_known", 4.0),
            ("gain_estimated", 4.0),
            ("untold", 1.0),
        ] {
            let s = servo[key]["ZD-III"]["slope"].as_f64().unwrap();
            assert!((s - expected).abs() < TOLERANCE, "{key}: {s}");
        }
        // Through the second-order servo the same, from its parameters or
        // identified online.
        let second = &j["real_plant"]["example1_second_order"];
        for (key, expected) in [
            ("model_known", 4.0),
            ("model_identified", 4.0),
            ("untold", 0.0),
        ] {
            let s = second[key]["ZD-III"]["slope"].as_f64().unwrap();
            assert!((s - expected).abs() < TOLERANCE, "{key}: {s}");
        }
    }

    #[test]
    fn a_wrong_slope_fails() {
        let s = SlopeSeries::new("x", 4.0, &[0.1, 0.05], vec![1e-2, 5e-3], 0.1);
        assert!((s.slope.unwrap() - 1.0).abs() < 1e-12);
        assert!(!s.passes());
        let nan = SlopeSeries::new(
            "y",
            1.0,
            &[0.1, 0.05, 0.01],
            vec![1e-2, 5e-3, f64::NAN],
            0.1,
        );
        assert!(!nan.passes());
        let floor = SlopeSeries::new("z", 1.0, &[0.1, 0.05, 0.01], vec![1e-14, 1e-15, 1e-16], 0.1);
        assert!(floor.slope.is_none() && !floor.passes());
    }
}
