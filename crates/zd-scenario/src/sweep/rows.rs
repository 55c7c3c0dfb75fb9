//! A point's runs as rows: the point's index and axis values, then every
//! figure of each run's JSON (docs/tracking.md), under a header that is
//! the same for every point, so that shards' rows concatenate.

use anyhow::Result;
use serde_json::Value;

use super::{Point, Sweep};
use crate::report::track::{report_json, track_scenario};

/// One row: column name to value (JSON's null where a run has none).
pub type Row = serde_json::Map<String, Value>;

/// The columns of a run in `zd track --json`'s `runs`, in order.
pub const RUN_COLUMNS: [&str; 33] = [
    "algorithm",
    "coefficients",
    "tau",
    "verdict",
    "warnings",
    "steps",
    "msste",
    "msste_orientation",
    "max_error",
    "actpu_ns",
    "median_ns",
    "p99_ns",
    "clamps",
    "damped_steps",
    "min_sigma",
    "h",
    "spectral_radius",
    "edge_of_range",
    "zero_unstable",
    "servo_gain",
    "identified_servo",
    "peak_velocity",
    "peak_acceleration",
    "peak_jerk",
    "limit_events",
    "min_limit_distance",
    "cycle_drift",
    "bound_steps",
    "status_steps",
    "broken_steps",
    "min_distance",
    "min_distance_pair",
    "collision_steps",
];

impl Sweep {
    /// Every row's columns: `point`, the axes' columns, [`RUN_COLUMNS`].
    pub fn header(&self) -> Vec<String> {
        let axes = self.columns().into_iter().map(str::to_string);
        std::iter::once("point".to_string())
            .chain(axes)
            .chain(RUN_COLUMNS.iter().map(|c| c.to_string()))
            .collect()
    }
}

/// Runs point `point` of `sweep` (`stop` asked every few thousand steps)
/// and gives one row per run (per algorithm and τ), in the header's order.
/// A run that did not track is a row with its verdict.
///
/// # Errors
/// A scenario that cannot be read, and "interrupted".
pub fn point_rows(
    sweep: &Sweep,
    point: &Point,
    stop: &mut dyn FnMut() -> bool,
) -> Result<Vec<Row>> {
    let scenario = sweep.scenario(point)?;
    let (scenario, runs) = track_scenario(scenario, stop)?;
    let doc = report_json(&scenario, &runs);
    let empty = Vec::new();
    let runs = doc["runs"].as_array().unwrap_or(&empty);
    Ok(runs.iter().map(|run| row(point, run)).collect())
}

/// One run's row.
fn row(point: &Point, run: &Value) -> Row {
    let mut row = Row::new();
    row.insert("point".into(), Value::from(point.index));
    for (column, value) in &point.columns {
        row.insert(
            column.clone(),
            serde_json::to_value(value).unwrap_or(Value::Null),
        );
    }
    for column in RUN_COLUMNS {
        row.insert(
            column.into(),
            run.get(column).cloned().unwrap_or(Value::Null),
        );
    }
    row
}

/// A value as a CSV cell: empty for null, a string as itself, a number as
/// JSON writes it (shortest round trip), a list or table as compact JSON.
pub fn cell(value: &Value) -> String {
    match value {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}
