//! `zd formula list | analyze`.

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use serde::Serialize;
use zd_core::Formula;
use zd_scenario::report::formula::{catalogue_entries, lookup, FormulaReport};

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
    /// Search the N-instant, precision-p family for the best 0-stable member.
    Design(DesignArgs),
    /// Scan a one-parameter family: stable gain range and parasitic radius
    /// against the free coefficient.
    Family(FamilyArgs),
}

/// Arguments of `zd formula design`.
#[derive(Args)]
pub struct DesignArgs {
    /// Number of instants N.
    #[arg(long)]
    instants: usize,
    /// Derivative precision p (the formula's error is O(tau^p)).
    #[arg(long)]
    order: usize,
    /// gain-range (maximise h_max), radius (minimise the best spectral
    /// radius) or noise-gain (minimise the noise gain at --h).
    #[arg(long, default_value = "gain-range")]
    objective: String,
    /// Same as --objective noise-gain (`--minimize noise-gain`).
    #[arg(long, value_name = "OBJECTIVE")]
    minimize: Option<String>,
    /// The gain at which the noise gain is judged.
    #[arg(long, default_value_t = 0.1)]
    h: f64,
    /// measured or commanded: the history the noise gain is judged with.
    #[arg(long, default_value = "measured")]
    history: String,
    /// Seed of the search.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Refuse members whose parasitic roots exceed this modulus.
    #[arg(long, default_value_t = 0.99)]
    max_parasitic: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Arguments of `zd formula family`.
#[derive(Args)]
pub struct FamilyArgs {
    /// Number of instants N.
    #[arg(long)]
    instants: usize,
    /// Derivative precision p; the family must have exactly one free coefficient (N = p + 2).
    #[arg(long)]
    order: usize,
    /// Scan the free coefficient a_{N-1} over [from, to].
    #[arg(long, default_value_t = -0.5, allow_hyphen_values = true)]
    from: f64,
    /// See --from.
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    to: f64,
    /// Points in the scan.
    #[arg(long, default_value_t = 401)]
    points: usize,
    /// Mark these formulas (catalogue names) on the plot.
    #[arg(long, value_delimiter = ',')]
    mark: Vec<String>,
    /// Write a plot, PNG or SVG by the file's extension.
    #[arg(long)]
    plot: Option<std::path::PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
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
    /// Also report the law at this gain h = λτ: its spectral radius and
    /// its noise gains (docs/formulas.md).
    #[arg(long, allow_hyphen_values = true)]
    h: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs a `zd formula` command.
pub fn run(cmd: FormulaCommand) -> Result<()> {
    match cmd {
        FormulaCommand::List { json } => list(json),
        FormulaCommand::Design(args) => design(args),
        FormulaCommand::Family(args) => family(args),
        FormulaCommand::Analyze(args) => {
            let formula = match (&args.name, &args.coeffs) {
                (Some(name), _) => lookup(name)?,
                (None, Some(coeffs)) => Formula::parse(coeffs).context("--coeffs")?,
                (None, None) => bail!("give --name or --coeffs"),
            };
            let mut report = FormulaReport::new(&formula)?;
            if let Some(h) = args.h {
                report.at_gain(&formula, h).context("--h")?;
            }
            if args.json {
                outln!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                out!("{}", report.text());
            }
            Ok(())
        }
    }
}

fn list(json: bool) -> Result<()> {
    let entries = catalogue_entries();
    if json {
        outln!("{}", serde_json::to_string_pretty(&entries)?);
    } else {
        // Columns as wide as their longest entry.
        let name = entries.iter().map(|e| e.name.len()).fold(4, usize::max);
        let tracker = entries
            .iter()
            .map(|e| e.algorithm.len())
            .fold(7, usize::max);
        // The formula's own truncation error is in the derivative, O(τ^p);
        // the tracking error it gives (MSSTE) is one power higher, O(τ^(p+1))
        // (docs/tracking.md).
        outln!(
            "{:<name$} {:<tracker$} {:>8} {:>10} {:>10}  reference",
            "name",
            "tracker",
            "instants",
            "derivative",
            "tracking"
        );
        for e in &entries {
            outln!(
                "{:<name$} {:<tracker$} {:>8} {:>10} {:>10}  {}",
                e.name,
                e.algorithm,
                e.instants,
                format!("O(τ^{})", e.order),
                format!("O(τ^{})", e.order + 1),
                e.reference
            );
        }
        outln!(
            "derivative: the formula's truncation error in the derivative; tracking: the steady-state tracking error (MSSTE) of its tracker, one power of τ higher"
        );
    }
    Ok(())
}

#[derive(Serialize)]
struct DesignReport {
    #[serde(flatten)]
    formula: FormulaReport,
    objective: &'static str,
    objective_value: f64,
    search_value: f64,
    parameters: Vec<String>,
    provenance: Provenance,
}

#[derive(Serialize)]
struct Provenance {
    instants: usize,
    order: usize,
    objective: &'static str,
    seed: u64,
    max_parasitic: f64,
    evaluations: usize,
    command: String,
}

/// The objective from `--objective`, or from `--minimize` (which names one
/// to minimise: only `noise-gain` is).
fn design_objective(args: &DesignArgs) -> Result<zd_core::formula::design::Objective> {
    use zd_core::formula::design::Objective;
    let (flag, name) = match &args.minimize {
        Some(name) => ("--minimize", name),
        None => ("--objective", &args.objective),
    };
    let objective = Objective::parse(name).ok_or_else(|| {
        anyhow::anyhow!("{flag}: {name:?} is not one of gain-range, radius, noise-gain")
    })?;
    if args.minimize.is_some() && !objective.minimizes() {
        anyhow::bail!("--minimize: {name:?} is maximised; use --objective {name}");
    }
    Ok(objective)
}

fn design(args: DesignArgs) -> Result<()> {
    use zd_core::formula::design::{design, DesignRequest};
    let objective = design_objective(&args)?;
    let history: zd_core::HistorySource = args
        .history
        .parse()
        .map_err(|e| anyhow::anyhow!("--history: {e}"))?;
    let mut req = DesignRequest::new(args.instants, args.order, objective, args.seed);
    req.max_parasitic = args.max_parasitic;
    req.h = args.h;
    req.history = history;
    let d = design(&req)?;
    let mut command = format!(
        "zd formula design --instants {} --order {} --objective {} --seed {} --max-parasitic {}",
        args.instants,
        args.order,
        objective.name(),
        args.seed,
        args.max_parasitic
    );
    if objective.minimizes() {
        command.push_str(&format!(" --h {} --history {history}", args.h));
    }
    let report = DesignReport {
        formula: FormulaReport::new(&d.formula)?,
        objective: objective.name(),
        objective_value: d.objective_value,
        search_value: d.search_value,
        parameters: d.parameters.iter().map(|p| p.to_string()).collect(),
        provenance: Provenance {
            instants: args.instants,
            order: args.order,
            objective: objective.name(),
            seed: args.seed,
            max_parasitic: args.max_parasitic,
            evaluations: d.evaluations,
            command: command.clone(),
        },
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        out!("{}", report.formula.text());
        outln!(
            "objective      {} = {:.6} (search reached {:.6})",
            objective.name(),
            d.objective_value,
            d.search_value
        );
        outln!("free params    {}", report.parameters.join(", "));
        outln!("provenance     {command} ({} evaluations)", d.evaluations);
    }
    Ok(())
}

#[derive(Serialize)]
struct FamilyPoint {
    parameter: f64,
    zero_stable: bool,
    max_parasitic_modulus: f64,
    h_max: f64,
}

fn family(args: FamilyArgs) -> Result<()> {
    use zd_core::formula::design::Family;
    let fam = Family::new(args.instants, args.order)?;
    anyhow::ensure!(
        fam.dimension() == 1,
        "--instants {} --order {}: the family has {} free coefficients; the scan needs exactly one (N = p + 2)",
        args.instants,
        args.order,
        fam.dimension()
    );
    anyhow::ensure!(
        args.from.is_finite() && args.to.is_finite() && args.from < args.to,
        "--from must be below --to"
    );
    anyhow::ensure!(
        args.points >= 2 && args.points <= 100_000,
        "--points must be between 2 and 100000"
    );
    let mut points = Vec::with_capacity(args.points);
    for i in 0..args.points {
        let t = args.from + (args.to - args.from) * i as f64 / (args.points - 1) as f64;
        let s = fam.evaluate(&[t], false)?;
        points.push(FamilyPoint {
            parameter: t,
            zero_stable: s.zero_stable,
            max_parasitic_modulus: s.max_parasitic_modulus,
            h_max: if s.zero_stable { s.h_max } else { 0.0 },
        });
    }
    let free_index = args.instants - 1;
    let mut marks = Vec::new();
    for name in &args.mark {
        let f = lookup(name)?;
        anyhow::ensure!(
            f.instants() == args.instants && f.order() >= args.order,
            "--mark {name}: not a member of this family"
        );
        let t = zd_core::to_f64(f.coefficients()[free_index]);
        let a = f.analyze()?;
        marks.push((
            name.clone(),
            t,
            a.gain_range().filter(|r| r.lo == 0.0).map_or(0.0, |r| r.hi),
            a.max_parasitic_modulus(),
        ));
    }
    if let Some(path) = &args.plot {
        zd_plot::write(&family_plot(&args, &points, &marks), path)
            .map_err(|e| anyhow::anyhow!("--plot: {e}"))?;
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&points)?);
        return Ok(());
    }
    let stable: Vec<&FamilyPoint> = points.iter().filter(|p| p.zero_stable).collect();
    match (stable.first(), stable.last()) {
        (Some(a), Some(b)) => outln!(
            "0-stable for a_{free_index} in about [{:.4}, {:.4}] (scan step {:.4})",
            a.parameter,
            b.parameter,
            (args.to - args.from) / (args.points - 1) as f64
        ),
        _ => outln!("no 0-stable member in [{}, {}]", args.from, args.to),
    }
    if let Some(best) = stable.iter().max_by(|a, b| {
        a.h_max
            .partial_cmp(&b.h_max)
            .unwrap_or(std::cmp::Ordering::Equal)
    }) {
        outln!("widest stable gain range: h_max = {:.6} at a_{free_index} = {:.4} (parasitic modulus {:.4})", best.h_max, best.parameter, best.max_parasitic_modulus);
    }
    for (name, t, h, r) in &marks {
        outln!("{name}: a_{free_index} = {t:.6}, h_max = {h:.6}, parasitic modulus {r:.4}");
    }
    Ok(())
}

fn family_plot(
    args: &FamilyArgs,
    points: &[FamilyPoint],
    marks: &[(String, f64, f64, f64)],
) -> zd_plot::Figure {
    use zd_plot::{Figure, Level, Marks, Panel, Series};
    let free = args.instants - 1;
    let h = vec![Series {
        points: points
            .iter()
            .filter(|p| p.zero_stable)
            .map(|p| [p.parameter, p.h_max])
            .collect(),
        color: "#1f77b4",
        dash: "",
        width: 2.0,
        label: "h_max (0-stable members)".into(),
        dots: false,
    }];
    let r = vec![Series {
        points: points
            .iter()
            .map(|p| [p.parameter, p.max_parasitic_modulus.min(2.0)])
            .collect(),
        color: "#2ca02c",
        dash: "",
        width: 2.0,
        label: "parasitic |eta| (up to 2)".into(),
        dots: false,
    }];

    const COLORS: [&str; 4] = ["#d62728", "#ff7f0e", "#9467bd", "#8c564b"];
    let (mut h_marks, mut r_marks) = (Vec::new(), Vec::new());
    for (i, (name, t, hm, rm)) in marks.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        h_marks.push(Marks {
            points: vec![[*t, *hm]],
            color,
            label: format!("{name} (h_max {hm:.4})"),
        });
        r_marks.push(Marks {
            points: vec![[*t, *rm]],
            color,
            label: name.clone(),
        });
    }
    let free_label = format!("free coefficient a_{free}");
    let mut left = Panel::new(
        format!(
            "{}-instant O(tau^{}) family: stable gain range (0, h_max)",
            args.instants, args.order
        ),
        &free_label,
        "h_max",
    );
    left.series = h;
    left.marks = h_marks;
    let mut right = Panel::new("largest parasitic root modulus", &free_label, "|eta|");
    right.series = r;
    right.marks = r_marks;
    right.levels.push(Level {
        value: 1.0,
        color: "#888888",
        label: "|eta| = 1".into(),
    });
    Figure {
        title: format!(
            "zd formula family --instants {} --order {}: scan of a_{free} over [{}, {}]",
            args.instants, args.order, args.from, args.to
        ),
        panels: vec![left, right],
        columns: 2,
    }
}
