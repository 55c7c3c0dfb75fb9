//! `zd formula analyze` and `zd formula list` as data: the reports their
//! `--json` prints, for the command and for the Python package.

use anyhow::{bail, Result};
use serde::Serialize;
use zd_core::{catalogue, Analysis, Formula, HistorySource, CATALOGUE};

/// A catalogue formula by name, or an error listing the names.
///
/// # Errors
/// An unknown name, with the known ones.
pub fn lookup(name: &str) -> Result<Formula> {
    match catalogue(name) {
        Some(f) => Ok(f),
        None => {
            let names: Vec<&str> = CATALOGUE.iter().map(|e| e.name).collect();
            bail!("unknown formula {name:?}; known: {}", names.join(", "))
        }
    }
}

/// One catalogue formula as `zd formula list --json` prints it.
#[derive(Serialize, Clone, Debug)]
pub struct CatalogueRow {
    /// Its name (`lzlm-2018`).
    pub name: &'static str,
    /// The tracker it makes (`ZD-III`).
    pub algorithm: &'static str,
    /// Number of instants.
    pub instants: usize,
    /// Derivative precision p (error O(τ^p)).
    pub order: usize,
    /// Where it comes from.
    pub reference: &'static str,
}

/// The catalogue, one entry per formula.
pub fn catalogue_entries() -> Vec<CatalogueRow> {
    CATALOGUE
        .iter()
        .map(|e| {
            let f = e.formula();
            CatalogueRow {
                name: e.name,
                algorithm: e.algorithm,
                instants: f.instants(),
                order: f.order(),
                reference: e.reference,
            }
        })
        .collect()
}

/// Everything `zd formula analyze` reports, in its JSON shape.
#[derive(Serialize)]
pub struct FormulaReport {
    name: String,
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
    /// With `--h`: the gain, its spectral radius and noise gains.
    #[serde(skip_serializing_if = "Option::is_none")]
    h: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    spectral_radius: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    noise_gain: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    noise_gain_commanded: Option<f64>,
    /// The analysis the report was read from, for [`FormulaReport::at_gain`].
    #[serde(skip)]
    analysis: Analysis,
}

impl FormulaReport {
    /// Analyses `formula` and collects the report.
    ///
    /// # Errors
    /// When the formula cannot be analysed.
    pub fn new(formula: &Formula) -> Result<Self> {
        let a: Analysis = formula.analyze()?;
        Ok(Self {
            name: formula.name().to_string(),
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
            h: None,
            spectral_radius: None,
            noise_gain: None,
            noise_gain_commanded: None,
            analysis: a,
        })
    }

    /// Adds the law at gain `h`: spectral radius and noise gains.
    ///
    /// # Errors
    /// When `h` is not a positive finite gain.
    pub fn at_gain(&mut self, formula: &Formula, h: f64) -> Result<()> {
        if !(h.is_finite() && h > 0.0) {
            anyhow::bail!("the gain h must be finite and positive, got {h}");
        }
        let a = &self.analysis;
        self.h = Some(h);
        self.spectral_radius = Some(formula.spectral_radius(h)?);
        self.noise_gain = Some(a.noise_gain(h, HistorySource::Measured)?);
        self.noise_gain_commanded = Some(a.noise_gain(h, HistorySource::Commanded)?);
        Ok(())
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
        if let (Some(h), Some(rho), Some(g), Some(gc)) = (
            self.h,
            self.spectral_radius,
            self.noise_gain,
            self.noise_gain_commanded,
        ) {
            let _ = writeln!(s, "at h = {h}     spectral radius {rho:.6}");
            let _ = writeln!(
                s,
                "noise gain     {g:.6} (measured history), {gc:.6} (commanded history): RMS error per RMS measurement noise"
            );
        }
        s
    }
}
