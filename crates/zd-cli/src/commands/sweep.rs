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

use super::track::RunsFailed;

/// `zd sweep` arguments.
#[derive(Args)]
pub struct SweepArgs {
    /// The sweep file (TOML): a base scenario, a [grid] and optionally [[robots]].
    pub file: PathBuf,
    /// Write one CSV row per run here (written to FILE.partial while the
    /// sweep runs, renamed when every point of the shard has run).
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
    let mut sink = args
        .out
        .as_deref()
        .map(|p| Sink::create(p, &header))
        .transpose()?;
    let rows = run_points(&sweep, range.clone(), jobs, &mut |rows| match &mut sink {
        Some(s) => s.write(&header, rows),
        None => Ok(()),
    });
    let rows = match (rows, &sink) {
        (Ok(rows), _) => rows,
        (Err(e), Some(s)) => {
            let kept = format!("the rows before it are in {}", shown(&s.partial));
            return Err(anyhow!("{e:#} ({kept})"));
        }
        (Err(e), None) => return Err(e),
    };
    if let Some(s) = sink {
        s.finish()?;
    }
    let summary = summary(&rows);
    if let Some(p) = &args.plot {
        zd_plot::write(&error_plot(&sweep, &summary), p).map_err(|e| anyhow!("--plot: {e}"))?;
    }
    if args.json {
        let doc = json!({
            "sweep": shown(&sweep.file),
            "shard": format!("{}/{}", shard.i, shard.n),
            "points": total,
            "shard_points": [range.start, range.end],
            "rows": rows,
            "summary": summary,
        });
        outln!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        print_summary(&sweep, shard, total, range.len(), &summary)?;
    }
    let failed = rows
        .iter()
        .any(|r| r.get("verdict").and_then(Value::as_str) == Some("failed"));
    if failed {
        return Err(RunsFailed.into());
    }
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

/// The CSV being written: `FILE.partial` until the sweep ends.
struct Sink {
    partial: PathBuf,
    target: PathBuf,
    out: csv::Writer<std::fs::File>,
}

impl Sink {
    fn create(target: &Path, header: &[String]) -> Result<Self> {
        let mut partial = target.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        let file = std::fs::File::create(&partial)
            .map_err(|e| anyhow!("--out: cannot write {}: {e}", shown(&partial)))?;
        let mut out = csv::Writer::from_writer(file);
        out.write_record(header)
            .map_err(|e| anyhow!("--out {}: {e}", shown(&partial)))?;
        Ok(Sink {
            partial,
            target: target.to_path_buf(),
            out,
        })
    }

    fn write(&mut self, header: &[String], rows: &[Row]) -> Result<()> {
        let named = |e: csv::Error| anyhow!("--out {}: {e}", shown(&self.partial));
        for row in rows {
            let cells = header
                .iter()
                .map(|c| row.get(c).map_or_else(String::new, cell));
            self.out.write_record(cells).map_err(named)?;
        }
        self.out
            .flush()
            .map_err(|e| anyhow!("--out {}: {e}", shown(&self.partial)))
    }

    fn finish(mut self) -> Result<()> {
        self.out
            .flush()
            .map_err(|e| anyhow!("--out {}: {e}", shown(&self.partial)))?;
        std::fs::rename(&self.partial, &self.target).map_err(|e| {
            anyhow!(
                "--out: cannot rename {} to {}: {e}",
                shown(&self.partial),
                shown(&self.target)
            )
        })
    }
}

/// Per algorithm: its verdicts counted, and per τ (in increasing order)
/// the runs' median steady-state error (msste, m).
fn summary(rows: &[Row]) -> Value {
    type Errors = Vec<(f64, Vec<f64>)>;
    let mut by: BTreeMap<String, (BTreeMap<String, u64>, Errors)> = BTreeMap::new();
    for row in rows {
        let text = |k: &str| {
            row.get(k)
                .and_then(Value::as_str)
                .unwrap_or("?")
                .to_string()
        };
        let entry = by.entry(text("algorithm")).or_default();
        *entry.0.entry(text("verdict")).or_default() += 1;
        let (Some(tau), Some(e)) = (
            row.get("tau").and_then(Value::as_f64),
            row.get("msste").and_then(Value::as_f64),
        ) else {
            continue;
        };
        match entry.1.iter_mut().find(|(t, _)| *t == tau) {
            Some((_, errors)) => errors.push(e),
            None => entry.1.push((tau, vec![e])),
        }
    }
    let algorithms: serde_json::Map<String, Value> = by
        .into_iter()
        .map(|(alg, (verdicts, mut errors))| {
            errors.sort_by(|a, b| a.0.total_cmp(&b.0));
            let per_tau: Vec<Value> = errors
                .into_iter()
                .map(|(tau, e)| json!({"tau": tau, "runs": e.len(), "median_msste": median(e)}))
                .collect();
            (alg, json!({"verdicts": verdicts, "by_tau": per_tau}))
        })
        .collect();
    Value::Object(algorithms)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The summary as two tables: verdicts per algorithm, and the median
/// steady-state error per algorithm and τ.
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
        outln!(
            "{alg:<12} {:>8} {:>9} {:>7}",
            count(v, "tracked"),
            count(v, "degraded"),
            count(v, "failed")
        );
    }
    outln!(
        "\n{:<12} {:>10} {:>6} {:>13} {:>6}",
        "algorithm",
        "tau",
        "runs",
        "median msste",
        "slope"
    );
    for (alg, v) in algorithms {
        // The log-log slope against the previous (smaller) τ: the order.
        let mut previous: Option<(f64, f64)> = None;
        for t in v["by_tau"].as_array().into_iter().flatten() {
            let e = t["median_msste"].as_f64().unwrap_or(f64::NAN);
            let tau = t["tau"].as_f64().unwrap_or(f64::NAN);
            let runs = t["runs"].as_u64().unwrap_or(0);
            let slope = previous.map_or_else(String::new, |(t0, e0)| {
                format!("{:.2}", (e / e0).ln() / (tau / t0).ln())
            });
            outln!("{alg:<12} {tau:>10} {runs:>6} {e:>13.3e} {slope:>6}");
            previous = Some((tau, e));
        }
    }
    Ok(())
}

/// The median steady-state error against τ, one line per algorithm.
fn error_plot(sweep: &Sweep, summary: &Value) -> zd_plot::Figure {
    let mut panel = zd_plot::Panel::new(
        "median steady-state error per algorithm",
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
