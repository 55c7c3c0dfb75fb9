//! Parameter sweeps (docs/sweeps.md): a sweep file read into a grid of
//! points over one scenario, the shard of them one machine runs, and each
//! point's runs as rows.
//!
//! A sweep file is a base scenario (`base = "scenario.toml"`, or the
//! scenario's keys inline beside the sweep's own), a `[grid]` of dotted
//! scenario keys to lists of values, and optionally `[[robots]]` entries
//! (`urdf`, `base`, `tip`, any other scenario key), which form the grid's
//! first axis. The points are every combination, the last axis fastest.
//! A row shows a grid key's value in the column `grid.KEY` (a run's own
//! figures, such as `tau`, keep their names) and a robot's in `robot`.

mod robots;
mod rows;

pub use rows::{cell, point_rows, Row, RUN_COLUMNS};

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Result};

use crate::scenario::{read_file, shown, Scenario};

/// The keys of a sweep file that are the sweep's, not the scenario's.
const SWEEP_KEYS: [&str; 4] = ["base", "grid", "robots", "max_points"];

/// The most points a sweep runs unless its file raises `max_points`.
pub const DEFAULT_MAX_POINTS: u64 = 100_000;

/// A read sweep file: the base scenario and the axes of its grid.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file.
    pub file: PathBuf,
    /// The file the scenario's relative paths are read against: the base
    /// scenario, or the sweep file when the scenario is inline.
    scenario_file: PathBuf,
    /// The scenario's keys, the sweep file's inline keys set over them.
    scenario: toml::Table,
    /// The axes in order: the robots first, then the grid's keys.
    axes: Vec<Axis>,
    /// How many points the file allows.
    max_points: u64,
}

/// One axis of the grid: a column's name and, per value, the value shown
/// in that column and the overrides it sets.
#[derive(Clone, Debug)]
struct Axis {
    column: String,
    values: Vec<(toml::Value, toml::Table)>,
}

/// One point of the grid: its index in the whole grid, the values of its
/// axes (one per column) and the overrides that make its scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// The point's index in the whole grid (0-based), shards or not.
    pub index: usize,
    /// Per axis: its column and this point's value.
    pub columns: Vec<(String, toml::Value)>,
    /// The dotted keys set in the base scenario.
    pub overrides: toml::Table,
}

/// Which part of the grid one machine runs: shard `i` of `n` (1-based), a
/// contiguous block, so that the shards' rows in order are the whole's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, 1 ..= `n`.
    pub i: usize,
    /// How many shards.
    pub n: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;

    /// `"i/N"` with 1 ≤ i ≤ N.
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let bad = || format!("shard {s:?}: expected i/N with 1 <= i <= N, e.g. 1/2");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let i: usize = i.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        if i == 0 || n == 0 || i > n {
            return Err(bad());
        }
        Ok(Shard { i, n })
    }
}

impl Shard {
    /// The whole grid.
    pub const ALL: Shard = Shard { i: 1, n: 1 };

    /// The indices of this shard's points among `points`.
    pub fn range(self, points: usize) -> std::ops::Range<usize> {
        let at = |k: usize| (k as u128 * points as u128 / self.n as u128) as usize;
        at(self.i - 1)..at(self.i)
    }
}

impl Sweep {
    /// Reads and checks a sweep file (not its points' scenarios: see
    /// [`Sweep::check`]).
    ///
    /// # Errors
    /// A file that cannot be read, a bad key, an empty axis, a robot entry
    /// without `urdf`, and a grid of more than `max_points` points, each
    /// naming the file and the key.
    pub fn load(file: &Path) -> Result<Self> {
        let text = read_file(file, zd_core::FileCap::SCENARIO, "sweep file")?;
        let mut table: toml::Table = toml::from_str(&text)
            .map_err(|e| anyhow!("{}: {}", shown(file), e.message().trim()))?;
        // Absolute, so that a robot's URDF is read from the sweep file's
        // folder whatever folder its scenario is read against.
        // (A bare file name's parent is the empty path: the current folder.)
        let parent = file.parent().filter(|p| !p.as_os_str().is_empty());
        let dir = std::path::absolute(parent.unwrap_or(Path::new(".")))
            .map_err(|e| anyhow!("{}: {e}", shown(file)))?;
        let dir = dir.as_path();
        let named = |key: &str| format!("{} {key}", shown(file));
        let max_points = match table.remove("max_points") {
            None => DEFAULT_MAX_POINTS,
            Some(toml::Value::Integer(n)) if n > 0 => n as u64,
            Some(v) => bail!(
                "{}: must be a positive integer, got {v}",
                named("max_points")
            ),
        };
        let mut axes = Vec::new();
        if let Some(v) = table.remove("robots") {
            axes.push(robots::axis(v, dir).map_err(|e| anyhow!("{}: {e}", named("robots")))?);
        }
        match table.remove("grid") {
            None => {}
            Some(toml::Value::Table(grid)) => {
                // `path.radius = [...]` unquoted is a table in TOML: its
                // leaves are the axes.
                let mut keys = toml::Table::new();
                flatten("", grid, &mut keys);
                for (key, values) in keys {
                    axes.push(
                        grid_axis(&key, values).map_err(|e| anyhow!("{}: {e}", named("[grid]")))?,
                    );
                }
            }
            Some(v) => bail!("{}: must be a table of lists, got {v}", named("grid")),
        }
        let (scenario_file, scenario) = base_scenario(table, file)?;
        let sweep = Sweep {
            file: file.to_path_buf(),
            scenario_file,
            scenario,
            axes,
            max_points,
        };
        sweep.count()?;
        Ok(sweep)
    }

    /// How many points the grid has.
    ///
    /// # Errors
    /// More than the file's `max_points`, with each axis's length.
    pub fn count(&self) -> Result<usize> {
        let total = self
            .axes
            .iter()
            .try_fold(1u64, |n, a| n.checked_mul(a.values.len() as u64));
        let shown_total = total.map_or_else(|| "more than 2^64".to_string(), |t| t.to_string());
        let total = total.unwrap_or(u64::MAX);
        if total > self.max_points {
            let sizes: Vec<String> = self
                .axes
                .iter()
                .map(|a| format!("{} {}", a.column, a.values.len()))
                .collect();
            bail!(
                "{}: the grid has {shown_total} points ({}), more than max_points = {}; \
                 raise max_points in the sweep file to run it",
                shown(&self.file),
                sizes.join(" x "),
                self.max_points
            );
        }
        Ok(total as usize)
    }

    /// The columns the points' values are shown in, in order.
    pub fn columns(&self) -> Vec<&str> {
        self.axes.iter().map(|a| a.column.as_str()).collect()
    }

    /// The grid's point `index` (the last axis fastest).
    ///
    /// # Panics
    /// Never for `index < count()`; beyond, the index wraps.
    pub fn point(&self, index: usize) -> Point {
        let mut columns = Vec::with_capacity(self.axes.len());
        let mut overrides = toml::Table::new();
        let mut rest = index;
        let mut picks = vec![0; self.axes.len()];
        for (k, axis) in self.axes.iter().enumerate().rev() {
            picks[k] = rest % axis.values.len();
            rest /= axis.values.len();
        }
        for (axis, &pick) in self.axes.iter().zip(&picks) {
            let (shown, sets) = &axis.values[pick];
            columns.push((axis.column.clone(), shown.clone()));
            overrides.extend(sets.clone());
        }
        Point {
            index,
            columns,
            overrides,
        }
    }

    /// The scenario of point `point`, read and checked, not run.
    ///
    /// # Errors
    /// The scenario's error, naming the point's values.
    pub fn scenario(&self, point: &Point) -> Result<Scenario> {
        crate::report::track::scenario_of_table(
            self.scenario.clone(),
            &self.scenario_file,
            &point.overrides,
        )
        .map_err(|e| anyhow!("{}: point {}: {e:#}", shown(&self.file), describe(point)))
    }

    /// Reads every point's scenario of `shard` before anything runs, so
    /// that a bad point (a missing URDF, a key the scenario does not know)
    /// stops the sweep at once.
    ///
    /// # Errors
    /// The first bad point's error.
    pub fn check(&self, shard: Shard) -> Result<()> {
        for i in shard.range(self.count()?) {
            self.scenario(&self.point(i))?;
        }
        Ok(())
    }

    /// The files the sweep reads: the sweep file, its base scenario, the
    /// robots' URDFs and the files the first point's scenario reads.
    pub fn input_files(&self) -> Vec<PathBuf> {
        let mut files = vec![self.file.clone(), self.scenario_file.clone()];
        for axis in &self.axes {
            for (_, sets) in &axis.values {
                if let Some(toml::Value::String(urdf)) = sets.get("urdf") {
                    files.push(PathBuf::from(urdf));
                }
            }
        }
        if self.count().is_ok_and(|n| n > 0) {
            if let Ok(s) = self.scenario(&self.point(0)) {
                files.extend(s.input_files());
            }
        }
        files
    }
}

/// A point's values as `key=value, …`, for its errors.
pub fn describe(point: &Point) -> String {
    if point.columns.is_empty() {
        return point.index.to_string();
    }
    let parts: Vec<String> = point
        .columns
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    format!("{} ({})", point.index, parts.join(", "))
}

/// A `[grid]` entry: its key and list of values.
fn grid_axis(key: &str, values: toml::Value) -> Result<Axis> {
    // `base` is the scenario's key here (the URDF's base link): a grid's
    // keys are all the scenario's.
    if key.is_empty()
        || key.split('.').any(str::is_empty)
        || (SWEEP_KEYS.contains(&key) && key != "base")
    {
        bail!("{key:?} is not a scenario key");
    }
    let toml::Value::Array(values) = values else {
        bail!("{key:?} must be a list of values, got {values}");
    };
    if values.is_empty() {
        bail!("{key:?} has no values");
    }
    let values = values
        .into_iter()
        .map(|v| (v.clone(), toml::Table::from_iter([(key.to_string(), v)])))
        .collect();
    Ok(Axis {
        column: format!("grid.{key}"),
        values,
    })
}

/// The base scenario: the file `base` names (relative to the sweep file),
/// or the sweep file's own keys; the sweep file's other keys set over it.
fn base_scenario(mut inline: toml::Table, file: &Path) -> Result<(PathBuf, toml::Table)> {
    let Some(base) = inline.remove("base") else {
        return Ok((file.to_path_buf(), inline));
    };
    let toml::Value::String(name) = base else {
        bail!(
            "{} base: must be a scenario file's path, got {base}",
            shown(file)
        );
    };
    let path = file.parent().unwrap_or(Path::new(".")).join(&name);
    let text = read_file(&path, zd_core::FileCap::SCENARIO, "scenario").map_err(|e| {
        anyhow!(
            "{} base: {e} (in a sweep file, base names the base scenario; \
             a URDF's base link goes in [[robots]] or [grid])",
            shown(file)
        )
    })?;
    let mut scenario: toml::Table =
        toml::from_str(&text).map_err(|e| anyhow!("{}: {}", shown(&path), e.message().trim()))?;
    if ["grid", "robots"].iter().any(|k| scenario.contains_key(*k)) {
        bail!(
            "{} base: {} is a sweep file, not a scenario",
            shown(file),
            shown(&path)
        );
    }
    let mut fixed = toml::Table::new();
    flatten("", inline, &mut fixed);
    for (key, value) in fixed {
        crate::report::track::set_dotted(&mut scenario, &key, value)
            .map_err(|e| anyhow!("{}: {e:#}", shown(file)))?;
    }
    Ok((path, scenario))
}

/// `table`'s leaves as dotted keys under `prefix` (a list of tables, such
/// as `[[obstacles]]`, is one leaf).
fn flatten(prefix: &str, table: toml::Table, into: &mut toml::Table) {
    for (key, value) in table {
        let dotted = if prefix.is_empty() {
            key
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            toml::Value::Table(t) => flatten(&dotted, t, into),
            leaf => {
                into.insert(dotted, leaf);
            }
        }
    }
}
