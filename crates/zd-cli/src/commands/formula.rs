//! `zd formula list | analyze`.

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use serde::Serialize;
use zd_core::{catalogue, Analysis, Formula, CATALOGUE};

/// `zd formula …`
#[derive(Subcommand)]
pub enum FormulaCommand {
    /// List the catalogue formulas.
    List {
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Analyse a catalogue formula (--name) or any formula (--coeffs).
    Analyze(AnalyzeArgs),
}

/// Arguments of `zd formula analyze`.
#[derive(Args)]
pub struct AnalyzeArgs {
    /// A catalogue name (see `zd formula list`) or algorithm (ZD-III).
    #[arg(long, conflicts_with = "coeffs", required_unless_present = "coeffs")]
    name: Option<String>,
    /// Coefficients a_0,…,a_{N-1}: fractions or exact decimals.
    #[arg(long, allow_hyphen_values = true)]
    coeffs: Option<String>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs a `zd formula` command.
pub fn run(cmd: FormulaCommand) -> Result<()> {
    match cmd {
        FormulaCommand::List { json } => list(json),
        FormulaCommand::Analyze(args) => {
            let formula = match (&args.name, &args.coeffs) {
                (Some(name), _) => lookup(name)?,
                (None, Some(coeffs)) => Formula::parse(coeffs).context("--coeffs")?,
                (None, None) => bail!("give --name or --coeffs"),
            };
            let report = FormulaReport::new(&formula)?;
            if args.json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                print!("{}", report.text());
            }
            Ok(())
        }
    }
}

/// A catalogue formula by name, or an error listing the names.
pub fn lookup(name: &str) -> Result<Formula> {
    match catalogue(name) {
        Some(f) => Ok(f),
        None => {
            let names: Vec<&str> = CATALOGUE.iter().map(|e| e.name).collect();
            bail!("unknown formula {name:?}; known: {}", names.join(", "))
        }
    }
}

#[derive(Serialize)]
struct ListEntry {
    name: &'static str,
    algorithm: &'static str,
    instants: usize,
    order: usize,
    reference: &'static str,
}

fn list(json: bool) -> Result<()> {
    let entries: Vec<ListEntry> = CATALOGUE
        .iter()
        .map(|e| {
            let f = e.formula();
            ListEntry {
                name: e.name,
                algorithm: e.algorithm,
                instants: f.instants(),
                order: f.order(),
                reference: e.reference,
            }
        })
        .collect();
    if json {
        println!("{}", serde_json::to_string_pretty(&entries)?);
    } else {
        println!(
            "{:<14} {:<8} {:>8} {:>6}  reference",
            "name", "tracker", "instants", "order"
        );
        for e in &entries {
            println!(
                "{:<14} {:<8} {:>8} {:>6}  {}",
                e.name,
                e.algorithm,
                e.instants,
                format!("τ^{}", e.order),
                e.reference
            );
        }
    }
    Ok(())
}

/// Everything `zd formula analyze` reports, in its JSON shape.
#[derive(Serialize)]
pub struct FormulaReport {
    name: &'static str,
    reference: &'static str,
    instants: usize,
    coefficients: Vec<String>,
    order: usize,
    error_constant: String,
    error_constant_f64: f64,
    roots: Vec<[f64; 2]>,
    root_moduli: Vec<f64>,
    zero_stable: bool,
    h_range: Option<[f64; 2]>,
    stable_intervals: Vec<[f64; 2]>,
    h_best: Option<f64>,
    rho_best: Option<f64>,
}

impl FormulaReport {
    /// Analyses `formula` and collects the report.
    pub fn new(formula: &Formula) -> Result<Self> {
        let a: Analysis = formula.analyze()?;
        Ok(Self {
            name: formula.name(),
            reference: formula.reference(),
            instants: formula.instants(),
            coefficients: formula
                .coefficients()
                .iter()
                .map(|c| c.to_string())
                .collect(),
            order: formula.order(),
            error_constant: formula.error_constant().to_string(),
            error_constant_f64: zd_core::to_f64(formula.error_constant()),
            roots: a.roots().iter().map(|z| [z.re, z.im]).collect(),
            root_moduli: a.roots().iter().map(|z| z.norm()).collect(),
            zero_stable: a.zero_stable(),
            h_range: a.gain_range().map(|r| [r.lo, r.hi]),
            stable_intervals: a.stable_intervals().iter().map(|r| [r.lo, r.hi]).collect(),
            h_best: a.best_gain().map(|b| b.0),
            rho_best: a.best_gain().map(|b| b.1),
        })
    }

    /// The report for a person.
    pub fn text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "formula        {} ({} instants)",
            self.name, self.instants
        );
        let _ = writeln!(s, "reference      {}", self.reference);
        let _ = writeln!(
            s,
            "coefficients   a_0..a_{} = {}",
            self.instants - 1,
            self.coefficients.join(", ")
        );
        let _ = writeln!(s, "precision      derivative error O(tau^{})", self.order);
        let _ = writeln!(
            s,
            "error constant M_{} = {} ({:.6e})",
            self.order + 1,
            self.error_constant,
            self.error_constant_f64
        );
        let _ = writeln!(s, "roots of P     (consistency root first)");
        for (z, m) in self.roots.iter().zip(&self.root_moduli) {
            let _ = writeln!(s, "  {:>+.6} {:>+.6}i   |eta| = {:.6}", z[0], z[1], m);
        }
        let _ = writeln!(
            s,
            "0-stable       {}",
            if self.zero_stable {
                "yes (root condition holds)"
            } else {
                "NO (root condition fails)"
            }
        );
        match self.h_range {
            Some([lo, hi]) => {
                let _ = writeln!(s, "stable h       ({lo:.6}, {hi:.10})");
            }
            None => {
                let _ = writeln!(
                    s,
                    "stable h       none: no gain h > 0 makes the ZD recursion stable"
                );
            }
        }
        if self.stable_intervals.len() > 1 {
            let _ = writeln!(s, "all intervals  {:?}", self.stable_intervals);
        }
        if let (Some(h), Some(rho)) = (self.h_best, self.rho_best) {
            let _ = writeln!(s, "best h         {h:.6} (spectral radius {rho:.6})");
        }
        s
    }
}
