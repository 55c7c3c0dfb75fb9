//! Whole runs: `zd.track(scenario)` and `zd.verify_order()`, the documents
//! `zd track --json` and `cargo xtask verify-order --json` print.

use std::path::PathBuf;

use pyo3::prelude::*;
use zd_control::Verdict;
use zd_scenario::report::track::report_json;

use crate::convert::{json_to_python, value_error};
use crate::TrackingError;

/// Runs every algorithm at every τ of the scenario file (docs/tracking.md)
/// and returns the dict `zd track --json` prints. `overrides` (a dict of
/// dotted keys, `{"tau": 0.005, "path.radius": 0.3}`) sets values of the
/// file before it is read (docs/sweeps.md). `html` (a path) writes the
/// runs' replay page there (docs/replay.md), as `zd track --html`. A
/// scenario that cannot be read, or a bad override, is a `ValueError`; when
/// `check` (the default) and a run did not track, `zd.TrackingError` is
/// raised with the dict as its `report` (the page is written first).
#[pyfunction]
#[pyo3(signature = (scenario, check = None, overrides = None, html = None))]
pub fn track<'py>(
    py: Python<'py>,
    scenario: PathBuf,
    check: Option<&Bound<'py, PyAny>>,
    overrides: Option<&Bound<'py, PyAny>>,
    html: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let check = crate::convert::flag(check, "check", true)?;
    let overrides = read_overrides(overrides)?;
    if let Some(path) = &html {
        zd_scenario::report::replay::check_page_path("html", path)
            .map_err(|e| value_error(format!("{e:#}")))?;
    }
    if html.is_some() && !zd_replay::has_viewer() {
        zd_replay::page("", &serde_json::Value::Null)
            .map_err(|e| value_error(format!("html: {e}")))?;
    }
    let result = interruptible(py, |stop| {
        let s = zd_scenario::report::track::scenario_with(&scenario, &overrides)?;
        if let Some(path) = &html {
            zd_scenario::outputs::check_distinct(&s.input_files(), &[("html", path.as_path())])?;
        }
        let (s, runs, frames) =
            zd_scenario::report::track::track_recorded(s, stop, html.is_some())?;
        if let Some(path) = &html {
            let kept: Vec<_> = runs.iter().zip(frames).collect();
            let page = zd_scenario::report::replay::html(&s, &kept)?;
            std::fs::write(path, page)
                .map_err(|e| anyhow::anyhow!("html: cannot write {}: {e}", path.display()))?;
        }
        let failed: Vec<String> = runs
            .iter()
            .filter(|r| r.verdict() == Verdict::Failed)
            .map(|r| format!("{}@{}", r.algorithm, r.tau))
            .collect();
        Ok((report_json(&s, &runs), failed))
    })?;
    let (doc, failed) = result.map_err(|e| value_error(format!("{e:#}")))?;
    let dict = json_to_python(py, &doc)?;
    if check && !failed.is_empty() {
        let err = TrackingError::new_err(format!("a run did not track: {}", failed.join(", ")));
        err.value(py).setattr("report", &dict)?;
        return Err(err);
    }
    Ok(dict)
}

/// `work` without the GIL, given a `stop` that checks for signals
/// (Ctrl-C) with the GIL taken back; the first error raised there ends the
/// work and is returned as it is.
fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl Send + FnOnce(&mut dyn FnMut() -> bool) -> anyhow::Result<T>,
) -> PyResult<anyhow::Result<T>> {
    let mut interrupt: Option<PyErr> = None;
    let mut stop = || match Python::attach(|py| py.check_signals()) {
        Ok(()) => false,
        Err(e) => {
            interrupt = Some(e);
            true
        }
    };
    let result = py.detach(|| work(&mut stop));
    match interrupt {
        Some(e) => Err(e),
        None => Ok(result),
    }
}

/// The overrides as a TOML table: a dict of dotted keys to values TOML
/// holds (numbers, strings, booleans, lists, dicts; None and NaN refused).
fn read_overrides(obj: Option<&Bound<'_, PyAny>>) -> PyResult<toml::Table> {
    match crate::convert::dict(obj, "overrides", "dotted keys")? {
        None => Ok(toml::Table::new()),
        Some(d) => crate::convert::read(d.as_any(), "overrides"),
    }
}

/// Measures every convergence order (`cargo xtask verify-order`) and
/// returns its JSON document as a dict; `quick` takes the test suite's
/// coarser grid (seconds instead of a minute).
#[pyfunction]
#[pyo3(signature = (quick = None))]
pub fn verify_order<'py>(
    py: Python<'py>,
    quick: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let quick = crate::convert::flag(quick, "quick", false)?;
    // Signals (Ctrl-C) are checked after every run of the checks.
    let interrupt = std::sync::Mutex::new(None);
    let stop = |_: &str| match Python::attach(|py| py.check_signals()) {
        Ok(()) => false,
        Err(e) => {
            if let Ok(mut slot) = interrupt.lock() {
                *slot = Some(e);
            }
            true
        }
    };
    let result = py.detach(|| zd_scenario::verify_order::run(quick, &stop).map(|r| r.to_json()));
    if let Some(e) = interrupt.into_inner().ok().flatten() {
        return Err(e);
    }
    let doc = result.map_err(|e| TrackingError::new_err(format!("{e:#}")))?;
    json_to_python(py, &doc)
}

/// The sweep file's points that `shard` (`(i, n)`, 1-based; the whole grid
/// when None) runs, as indices into its grid, after reading every one of
/// their scenarios (docs/sweeps.md). A bad sweep file or point is a
/// `ValueError` naming it.
#[pyfunction]
#[pyo3(name = "_sweep_points", signature = (sweep, shard = None))]
pub fn sweep_points(
    py: Python<'_>,
    sweep: PathBuf,
    shard: Option<(usize, usize)>,
) -> PyResult<Vec<usize>> {
    let shard = match shard {
        None => zd_scenario::sweep::Shard::ALL,
        Some((i, n)) => format!("{i}/{n}").parse().map_err(value_error)?,
    };
    py.detach(|| {
        let sweep = zd_scenario::sweep::Sweep::load(&sweep)?;
        sweep.check(shard)?;
        Ok(shard.range(sweep.count()?).collect())
    })
    .map_err(|e: anyhow::Error| value_error(format!("{e:#}")))
}

/// Runs point `index` of the sweep file and returns its rows (one dict per
/// run), as `zd sweep --json` gives them.
#[pyfunction]
#[pyo3(name = "_sweep_point")]
pub fn sweep_point<'py>(
    py: Python<'py>,
    sweep: PathBuf,
    index: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let rows = interruptible(py, |stop| {
        let sweep = zd_scenario::sweep::Sweep::load(&sweep)?;
        if index >= sweep.count()? {
            anyhow::bail!(
                "{}: no point {index}",
                zd_scenario::scenario::shown(&sweep.file)
            );
        }
        zd_scenario::sweep::point_rows(&sweep, &sweep.point(index), stop)
    })?
    .map_err(|e| value_error(format!("{e:#}")))?;
    json_to_python(
        py,
        &serde_json::Value::from(
            rows.into_iter()
                .map(serde_json::Value::Object)
                .collect::<Vec<_>>(),
        ),
    )
}
