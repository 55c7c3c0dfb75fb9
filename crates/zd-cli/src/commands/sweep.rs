//! `zd sweep SWEEP.toml [--out ROWS.csv] [--shard i/N] [--jobs N] [--json]`:
//! every point of a sweep file's grid (docs/sweeps.md), one CSV row per
//! run, and a summary per algorithm.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;

use anyhow::{anyhow, Context, Result};
use clap::Args;
use serde_json::{json, Value};
use zd_scenario::scenario::shown;
use zd_scenario::sweep::{cell, point_rows, Row, Shard, Sweep};

use super::outputs::Staged;
use super::track::RunsFailed;

/// `zd sweep` arguments.
#[derive(Args)]
pub struct SweepArgs {
    /// The sweep file (TOML): a base scenario, a `[grid]` and optionally `[[robots]]`.
    pub file: PathBuf,
    /// Write one row per run here: CSV (through a temporary file beside
    /// it, renamed when every point of the shard has run; kept and named
    /// when the sweep stops), or Parquet for a name ending in .parquet
    /// (written when the sweep ends).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Run only shard i of N (a contiguous block of the grid's points), so
    /// that N machines split the grid; the shards' rows in order are the whole's.
    #[arg(long, value_name = "i/N")]
    pub shard: Option<Shard>,
    /// Points run at once (default: the machine's cores).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Print the rows and the summary as JSON instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Draw the median steady-state error against tau per algorithm
    /// (log-log) to FILE.png or FILE.svg.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

/// Runs `zd sweep`.
pub fn run(args: SweepArgs) -> Result<()> {
    if let Some(p) = &args.plot {
        zd_plot::Format::from_path(p).map_err(|e| anyhow!("--plot: {e}"))?;
    }
    let sweep = Sweep::load(&args.file)?;
    let shard = args.shard.unwrap_or(Shard::ALL);
    let total = sweep.count()?;
    let range = shard.range(total);
    sweep.check(shard)?;
    let jobs = match args.jobs {
        Some(0) => anyhow::bail!("--jobs: must be at least 1"),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let header = sweep.header();
    let Outputs {
        parquet: parquet_out,
        mut sink,
        plot,
    } = Outputs::open(&args, &sweep, &header)?;
    if range.is_empty() {
        eprintln!(
            "zd sweep: shard {}/{} has no points (the grid has {total})",
            shard.i, shard.n
        );
    }
    let rows = run_points(&sweep, range.clone(), jobs, &mut |rows| match &mut sink {
        Some(s) => s.write(&header, rows),
        None => Ok(()),
    });
    let rows = match (rows, sink) {
        (Ok(rows), Some(s)) => s.finish().map(|()| rows)?,
        (Ok(rows), None) => rows,
        (Err(e), Some(s)) => {
            let kept = s.keep();
            return Err(anyhow!(
                "{e:#} (the rows before it are in {})",
                shown(&kept)
            ));
        }
        (Err(e), None) => return Err(e),
    };
    if let (Some((staged, file)), Some(p)) = (parquet_out, &args.out) {
        super::sweep_parquet::write(file, &header, &rows)
            .map_err(|e| anyhow!("--out {}: {e:#}", shown(p)))?;
        staged.commit()?;
    }
    let summary = summary(&rows);
    if let (Some((staged, _)), Some(p)) = (plot, &args.plot) {
        zd_plot::write(&error_plot(&sweep, &summary), staged.path())
            .map_err(|e| anyhow!("--plot {}: {e}", shown(p)))?;
        staged.commit()?;
    }
    let printed = if args.json {
        print_json(&sweep, shard, total, &range, &rows, summary)
    } else {
        print_summary(&sweep, shard, total, range.len(), &summary)
    };
    // A run that failed is said by the exit status even when nobody reads
    // the tables (a closed pipe).
    if rows
        .iter()
        .any(|r| r.get("verdict").and_then(Value::as_str) == Some("failed"))
    {
        return Err(RunsFailed.into());
    }
    printed
}

/// The outputs a sweep writes, opened (and checked against its inputs)
/// before anything runs.
struct Outputs {
    parquet: Option<(Staged, std::fs::File)>,
    sink: Option<Sink>,
    plot: Option<(Staged, std::fs::File)>,
}

impl Outputs {
    fn open(args: &SweepArgs, sweep: &Sweep, header: &[String]) -> Result<Self> {
        let outputs: Vec<(&str, &Path)> = [("--out", &args.out), ("--plot", &args.plot)]
            .into_iter()
            .filter_map(|(flag, p)| p.as_deref().map(|p| (flag, p)))
            .collect();
        super::outputs::check_distinct(&sweep.input_files(), &outputs)?;
        let out = args.out.as_deref();
        let parquet = out.filter(|p| p.extension().is_some_and(|e| e == "parquet"));
        let parquet = parquet.map(|p| Staged::create("--out", p)).transpose()?;
        let csv = out.filter(|_| parquet.is_none());
        let sink = csv.map(|p| Sink::create(p, header)).transpose()?;
        let plot = args
            .plot
            .as_deref()
            .map(|p| Staged::create("--plot", p))
            .transpose()?;
        Ok(Outputs {
            parquet,
            sink,
            plot,
        })
    }
}

fn print_json(
    sweep: &Sweep,
    shard: Shard,
    total: usize,
    range: &std::ops::Range<usize>,
    rows: &[Row],
    summary: Value,
) -> Result<()> {
    let doc = json!({
        "sweep": shown(&sweep.file),
        "shard": format!("{}/{}", shard.i, shard.n),
        "points": total,
        "shard_points": [range.start, range.end],
        "rows": rows,
        "summary": summary,
    });
    outln!("{}", serde_json::to_string_pretty(&doc)?);
    Ok(())
}

/// Runs the points of `range` on `jobs` threads, handing each point's rows
/// to `write` in the grid's order, and returns them all.
fn run_points(
    sweep: &Sweep,
    range: std::ops::Range<usize>,
    jobs: usize,
    write: &mut dyn FnMut(&[Row]) -> Result<()>,
) -> Result<Vec<Row>> {
    let next = AtomicUsize::new(range.start);
    let stop = AtomicBool::new(false);
    let (send, receive) = mpsc::channel::<(usize, Result<Vec<Row>>)>();
    std::thread::scope(|scope| {
        for _ in 0..jobs.min(range.len()).max(1) {
            let send = send.clone();
            let (next, stop) = (&next, &stop);
            scope.spawn(move || loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= range.end || stop.load(Ordering::Relaxed) {
                    return;
                }
                let rows = run_point(sweep, i, stop);
                if send.send((i, rows)).is_err() {
                    return;
                }
            });
        }
        drop(send);
        let collected = in_order(range.start, receive, write);
        if collected.is_err() {
            stop.store(true, Ordering::Relaxed);
        }
        collected
    })
}

/// Point `i`'s rows; a panic inside is this point's error, not the
/// sweep's crash.
fn run_point(sweep: &Sweep, i: usize, stop: &AtomicBool) -> Result<Vec<Row>> {
    let point = sweep.point(i);
    let run = || point_rows(sweep, &point, &mut || stop.load(Ordering::Relaxed));
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(run)).unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(anyhow!(
            "{}: panicked: {what}",
            zd_scenario::sweep::describe(&point)
        ))
    })
}

/// The points' rows as they arrive, handed on in the grid's order; the
/// first error ends the sweep (the rows before it are written).
fn in_order(
    start: usize,
    receive: mpsc::Receiver<(usize, Result<Vec<Row>>)>,
    write: &mut dyn FnMut(&[Row]) -> Result<()>,
) -> Result<Vec<Row>> {
    let mut waiting = BTreeMap::new();
    let mut due = start;
    let mut all = Vec::new();
    for (i, rows) in receive {
        waiting.insert(i, rows);
        while let Some(rows) = waiting.remove(&due) {
            let rows = rows.with_context(|| format!("the sweep stopped at point {due}"))?;
            write(&rows)?;
            all.extend(rows);
            due += 1;
        }
    }
    Ok(all)
}

/// The CSV being written, through a temporary file beside its target
/// until the sweep ends.
struct Sink {
    shown: String,
    staged: Staged,
    out: csv::Writer<std::fs::File>,
}

impl Sink {
    fn create(target: &Path, header: &[String]) -> Result<Self> {
        let (staged, file) = Staged::create("--out", target)?;
        let mut sink = Sink {
            shown: format!("--out {}", shown(target)),
            staged,
            out: csv::Writer::from_writer(file),
        };
        // The header at once: a sweep stopped early leaves a CSV with it.
        sink.write_record(header.iter().cloned())?;
        Ok(sink)
    }

    fn write_record(&mut self, cells: impl Iterator<Item = String>) -> Result<()> {
        self.out
            .write_record(cells)
            .map_err(|e| anyhow!("{}: {e}", self.shown))?;
        self.out.flush().map_err(|e| anyhow!("{}: {e}", self.shown))
    }

    fn write(&mut self, header: &[String], rows: &[Row]) -> Result<()> {
        for row in rows {
            self.write_record(
                header
                    .iter()
                    .map(|c| row.get(c).map_or_else(String::new, cell)),
            )?;
        }
        Ok(())
    }

    /// Every row is written: the CSV takes its target's place.
    fn finish(mut self) -> Result<()> {
        self.out
            .flush()
            .map_err(|e| anyhow!("{}: {e}", self.shown))?;
        drop(self.out);
        self.staged.commit()
    }

    /// The sweep stopped: the rows so far are kept where they are.
    fn keep(mut self) -> PathBuf {
        let _ = self.out.flush();
        self.staged.keep()
    }
}

/// Per algorithm: its verdicts counted, and per τ (in increasing order)
/// how many runs there were, how many tracked (`tracked` or `degraded`),
/// and their median steady-state error (msste, m): a failed run's error is
/// not a tracking error, and a run that ended in an error has none.
fn summary(rows: &[Row]) -> Value {
    type PerTau = Vec<(f64, u64, Vec<f64>)>;
    let mut by: BTreeMap<String, (BTreeMap<String, u64>, PerTau)> = BTreeMap::new();
    for row in rows {
        let text = |k: &str| {
            row.get(k)
                .and_then(Value::as_str)
                .unwrap_or("?")
                .to_string()
        };
        let entry = by.entry(text("algorithm")).or_default();
        let verdict = text("verdict");
        *entry.0.entry(verdict.clone()).or_default() += 1;
        let Some(tau) = row.get("tau").and_then(Value::as_f64) else {
            continue;
        };
        let at = entry
            .1
            .iter()
            .position(|(t, _, _)| *t == tau)
            .unwrap_or_else(|| {
                entry.1.push((tau, 0, Vec::new()));
                entry.1.len() - 1
            });
        entry.1[at].1 += 1;
        match row.get("msste").and_then(Value::as_f64) {
            Some(e) if verdict != "failed" => entry.1[at].2.push(e),
            _ => {}
        }
    }
    let algorithms: serde_json::Map<String, Value> = by
        .into_iter()
        .map(|(alg, (verdicts, mut per_tau))| {
            per_tau.sort_by(|a, b| a.0.total_cmp(&b.0));
            let per_tau: Vec<Value> = per_tau
                .into_iter()
                .map(|(tau, runs, e)| {
                    json!({"tau": tau, "runs": runs, "tracked": e.len(), "median_msste": median(e)})
                })
                .collect();
            (alg, json!({"verdicts": verdicts, "by_tau": per_tau}))
        })
        .collect();
    Value::Object(algorithms)
}

/// The median (None of no values).
fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}

/// The summary as two tables: verdicts per algorithm, and per algorithm
/// and τ the tracked runs' median steady-state error and its slope.
fn print_summary(sweep: &Sweep, shard: Shard, total: usize, ran: usize, s: &Value) -> Result<()> {
    outln!(
        "sweep {}: {ran} of {total} points (shard {}/{})",
        shown(&sweep.file),
        shard.i,
        shard.n
    );
    outln!(
        "{:<12} {:>8} {:>9} {:>7}",
        "algorithm",
        "tracked",
        "degraded",
        "failed"
    );
    let empty = serde_json::Map::new();
    let algorithms = s.as_object().unwrap_or(&empty);
    let count = |v: &Value, k: &str| v["verdicts"].get(k).and_then(Value::as_u64).unwrap_or(0);
    for (alg, v) in algorithms {
        let [t, d, f] = ["tracked", "degraded", "failed"].map(|k| count(v, k));
        outln!("{alg:<12} {t:>8} {d:>9} {f:>7}");
    }
    outln!(
        "\n{:<12} {:>10} {:>9} {:>13} {:>6}",
        "algorithm",
        "tau",
        "tracked",
        "median msste",
        "slope"
    );
    for (alg, v) in algorithms {
        // The log-log slope against the previous (smaller) τ: the order.
        let mut previous: Option<(f64, f64)> = None;
        for t in v["by_tau"].as_array().into_iter().flatten() {
            let e = t["median_msste"].as_f64();
            let tau = t["tau"].as_f64().unwrap_or(f64::NAN);
            let of = format!("{}/{}", t["tracked"], t["runs"]);
            let slope = match (previous, e) {
                (Some((t0, e0)), Some(e)) if e > 0.0 && e0 > 0.0 && tau > t0 => {
                    format!("{:.2}", (e / e0).ln() / (tau / t0).ln())
                }
                _ => String::new(),
            };
            let shown_e = e.map_or_else(|| "-".to_string(), |e| format!("{e:.3e}"));
            outln!("{alg:<12} {tau:>10} {of:>9} {shown_e:>13} {slope:>6}");
            previous = e.map(|e| (tau, e));
        }
    }
    Ok(())
}

/// The median steady-state error against τ, one line per algorithm.
fn error_plot(sweep: &Sweep, summary: &Value) -> zd_plot::Figure {
    let mut panel = zd_plot::Panel::new(
        "median steady-state error of the tracked runs",
        "tau (s)",
        "median msste (m)",
    );
    panel.x_scale = zd_plot::Scale::Log;
    panel.y_scale = zd_plot::Scale::Log;
    let empty = serde_json::Map::new();
    let algorithms = summary.as_object().unwrap_or(&empty);
    for (k, (alg, v)) in algorithms.iter().enumerate() {
        let points = v["by_tau"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|t| Some([t["tau"].as_f64()?, t["median_msste"].as_f64()?]))
            .collect();
        let color = super::track_plot::COLORS[k % super::track_plot::COLORS.len()];
        panel.series.push(zd_plot::Series {
            dots: true,
            ..zd_plot::Series::line(points, color, alg.clone())
        });
    }
    zd_plot::Figure {
        title: format!("zd sweep {}", shown(&sweep.file)),
        panels: vec![panel],
        columns: 1,
    }
}
