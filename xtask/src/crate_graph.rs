//! `cargo xtask crate-graph [--check]`: the picture of the workspace's
//! crates and their dependencies, drawn from `cargo metadata` into
//! `docs/img/crates.svg` (docs/architecture.md shows it). Each crate sits
//! one row above the highest crate it depends on; each arrow carries a
//! `<title>` naming its edge, which the workspace tests compare with
//! `cargo metadata` so that the picture cannot go stale.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};
use serde_json::Value;

/// Options of one run.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct Options {
    /// Fail (exit 1) if the checked-in picture differs, instead of writing it.
    #[arg(long)]
    pub check: bool,
}

/// One dependency edge: `from` depends on `to`; `dev` for a
/// dev-dependency only.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Edge {
    from: String,
    to: String,
    dev: bool,
}

/// The repository's root (xtask lives one folder below it).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The zd packages of a manifest and their zd dependencies.
fn edges_of(manifest: &Path) -> Result<(Vec<String>, Vec<Edge>)> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .arg("--manifest-path")
        .arg(manifest)
        .output()
        .context("running cargo metadata")?;
    if !out.status.success() {
        bail!("cargo metadata: {}", String::from_utf8_lossy(&out.stderr));
    }
    let meta: Value = serde_json::from_slice(&out.stdout)?;
    let ours = |n: &str| n.starts_with("zd-") || n == "xtask";
    let (mut names, mut edges) = (Vec::new(), Vec::new());
    for p in meta["packages"].as_array().into_iter().flatten() {
        let from = p["name"].as_str().unwrap_or_default().to_string();
        if from == "zd-workspace-tests" {
            continue; // the workspace's own checks, not a crate of the design
        }
        let mut deps: BTreeMap<String, bool> = BTreeMap::new();
        for d in p["dependencies"].as_array().into_iter().flatten() {
            let name = d["name"].as_str().unwrap_or_default();
            if ours(name) {
                let dev = d["kind"].as_str() == Some("dev");
                let e = deps.entry(name.to_string()).or_insert(dev);
                *e &= dev;
            }
        }
        edges.extend(deps.into_iter().map(|(to, dev)| Edge {
            from: from.clone(),
            to,
            dev,
        }));
        names.push(from);
    }
    Ok((names, edges))
}

/// Every crate of the workspace and of the fuzz workspace, with its edges.
pub fn graph() -> Result<(Vec<String>, Vec<Edge>)> {
    let (mut names, mut edges) = edges_of(&root().join("Cargo.toml"))?;
    let (n, e) = edges_of(&root().join("fuzz/Cargo.toml"))?;
    names.extend(n);
    edges.extend(e);
    names.sort();
    edges.sort();
    Ok((names, edges))
}

/// The edges not implied by others: `a -> c` is left out when `a` reaches
/// `c` through another of its dependencies (normal edges through normal
/// ones; a dev edge through any).
fn reduced(edges: &[Edge]) -> Vec<Edge> {
    let reaches = |from: &str, to: &str, skip: &Edge| -> bool {
        let mut stack: Vec<&str> = edges
            .iter()
            .filter(|e| e.from == from && *e != skip && (skip.dev || !e.dev))
            .map(|e| e.to.as_str())
            .collect();
        let mut seen: Vec<&str> = Vec::new();
        while let Some(n) = stack.pop() {
            if n == to {
                return true;
            }
            if !seen.contains(&n) {
                seen.push(n);
                stack.extend(
                    edges
                        .iter()
                        .filter(|e| e.from == n && !e.dev)
                        .map(|e| e.to.as_str()),
                );
            }
        }
        false
    };
    edges
        .iter()
        .filter(|e| !reaches(&e.from, &e.to, e))
        .cloned()
        .collect()
}

/// Each crate's row: one above the highest of its dependencies
/// (dev-dependencies included); a crate nothing depends on (an
/// application) sits in the top row, and one that depends on none just
/// below its lowest dependent.
fn rows(names: &[String], edges: &[Edge]) -> BTreeMap<String, usize> {
    let mut row: BTreeMap<String, usize> = names.iter().map(|n| (n.clone(), 0)).collect();
    // At most one pass per crate: the graph is acyclic (cargo refuses cycles
    // of normal dependencies; a dev cycle would stop at the bound).
    for _ in 0..names.len() {
        for e in edges {
            let below = row.get(&e.to).copied().unwrap_or(0) + 1;
            let r = row.entry(e.from.clone()).or_insert(0);
            *r = (*r).max(below);
        }
    }
    let top = row.values().copied().max().unwrap_or(0);
    for n in names {
        if !edges.iter().any(|e| &e.to == n) {
            row.insert(n.clone(), top);
        }
    }
    // A crate that depends on none sits just below its lowest dependent.
    for n in names {
        let leaf = !edges.iter().any(|e| &e.from == n);
        let lowest = edges
            .iter()
            .filter(|e| &e.to == n)
            .map(|e| row[&e.from])
            .min();
        if let (true, Some(l)) = (leaf, lowest) {
            row.insert(n.clone(), l.saturating_sub(1));
        }
    }
    row
}

const BOX_W: f64 = 150.0;
const BOX_H: f64 = 34.0;
const GAP_X: f64 = 30.0;
const GAP_Y: f64 = 70.0;
const PAD: f64 = 20.0;

/// Each crate's box (its top-left corner) and the picture's size: rows
/// from the top, each row's crates ordered by the mean position of the
/// crates above that depend on them, so that arrows cross little.
fn layout(names: &[String], edges: &[Edge]) -> (BTreeMap<String, (f64, f64)>, f64, f64) {
    let row = rows(names, edges);
    let top = row.values().copied().max().unwrap_or(0);
    let mut by_row: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    for n in names {
        by_row.entry(row[n]).or_default().push(n.clone());
    }
    let widest = by_row.values().map(Vec::len).max().unwrap_or(1) as f64;
    let width = 2.0 * PAD + widest * BOX_W + (widest - 1.0) * GAP_X;
    let height = 2.0 * PAD + (top as f64 + 1.0) * BOX_H + top as f64 * GAP_Y + 24.0;
    let mut at: BTreeMap<String, (f64, f64)> = BTreeMap::new();
    for (r, crates) in by_row.iter().rev() {
        let mean_x = |n: &String| {
            let xs: Vec<f64> = edges
                .iter()
                .filter(|e| &e.to == n)
                .filter_map(|e| at.get(&e.from).map(|p| p.0))
                .collect();
            if xs.is_empty() {
                f64::INFINITY
            } else {
                xs.iter().sum::<f64>() / xs.len() as f64
            }
        };
        let mut keyed: Vec<(f64, String)> = crates.iter().map(|n| (mean_x(n), n.clone())).collect();
        keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
        let k = keyed.len() as f64;
        let x0 = 0.5 * (width - (k * BOX_W + (k - 1.0) * GAP_X));
        let y = PAD + (top - *r) as f64 * (BOX_H + GAP_Y);
        for (i, (_, n)) in keyed.into_iter().enumerate() {
            at.insert(n, (x0 + i as f64 * (BOX_W + GAP_X), y));
        }
    }
    (at, width, height)
}

/// An arrow's points from the bottom of the box at `from` to the top of the
/// box at `to`: straight, except that where it would cross a box of a row
/// in between it passes through the gap beside that box.
fn route(at: &BTreeMap<String, (f64, f64)>, from: &(f64, f64), to: &(f64, f64)) -> String {
    let (x1, y1) = (from.0 + 0.5 * BOX_W, from.1 + BOX_H);
    let (x2, y2) = (to.0 + 0.5 * BOX_W, to.1);
    let mut points = vec![(x1, y1)];
    let mut rows: Vec<f64> = at
        .values()
        .map(|p| p.1)
        .filter(|&y| y > from.1 && y < to.1)
        .collect();
    rows.sort_by(f64::total_cmp);
    rows.dedup();
    for y in rows {
        let (px, py) = *points.last().unwrap_or(&(x1, y1));
        let frac = (y + 0.5 * BOX_H - py) / (y2 - py);
        let x = px + frac * (x2 - px);
        let hit = at
            .values()
            .find(|b| b.1 == y && x > b.0 - 6.0 && x < b.0 + BOX_W + 6.0);
        if let Some(b) = hit {
            let side = if x < b.0 + 0.5 * BOX_W {
                b.0 - 0.5 * GAP_X
            } else {
                b.0 + BOX_W + 0.5 * GAP_X
            };
            points.push((side, y));
            points.push((side, y + BOX_H));
        }
    }
    points.push((x2, y2));
    points
        .iter()
        .map(|(x, y)| format!("{x:.1},{y:.1}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The picture as SVG text: rows from the top (applications) to the bottom
/// (crates that depend on none), arrows from a crate to what it depends on,
/// dashed for dev-dependencies.
pub fn svg(names: &[String], edges: &[Edge]) -> String {
    let edges = &reduced(edges);
    let (at, width, height) = layout(names, edges);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="DejaVu Sans, sans-serif" font-size="14">"##
    );
    s.push_str(concat!(
        r##"<defs><marker id="arrow" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="7" markerHeight="7" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#555"/></marker></defs>"##,
        "\n",
        r##"<rect width="100%" height="100%" fill="white"/>"##,
        "\n"
    ));
    for e in edges {
        let points = route(&at, &at[&e.from], &at[&e.to]);
        let dash = if e.dev {
            r#" stroke-dasharray="5 4""#
        } else {
            ""
        };
        let _ = writeln!(
            s,
            r##"<polyline points="{points}" fill="none" stroke="#555" stroke-width="1.3"{dash} marker-end="url(#arrow)"><title>{} -> {}{}</title></polyline>"##,
            e.from,
            e.to,
            if e.dev { " (dev)" } else { "" }
        );
    }
    for (n, (x, y)) in &at {
        let _ = writeln!(
            s,
            r##"<rect x="{x:.1}" y="{y:.1}" width="{BOX_W}" height="{BOX_H}" rx="6" fill="#eef3fb" stroke="#1f77b4"/><text x="{:.1}" y="{:.1}" text-anchor="middle">{n}</text>"##,
            x + 0.5 * BOX_W,
            y + 0.5 * BOX_H + 5.0
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="{PAD}" y="{:.1}" font-size="12" fill="#555">arrow: depends on (one implied by others left out); dashed: dev-dependency only. From cargo metadata (cargo xtask crate-graph).</text>"##,
        height - 10.0
    );
    s.push_str("</svg>\n");
    s
}

/// The picture's path in the repository.
pub fn picture_path() -> PathBuf {
    root().join("docs/img/crates.svg")
}

/// `cargo xtask crate-graph [--check]`; `Ok(false)` when `--check` finds
/// the picture stale.
pub fn main(opts: &Options) -> Result<bool> {
    let (names, edges) = graph()?;
    let text = svg(&names, &edges);
    let path = picture_path();
    if opts.check {
        let old = std::fs::read_to_string(&path).unwrap_or_default();
        let fresh = old == text;
        println!(
            "crate-graph: {} {}",
            path.display(),
            if fresh {
                "is current"
            } else {
                "is STALE (run cargo xtask crate-graph)"
            }
        );
        return Ok(fresh);
    }
    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(from: &str, to: &str, dev: bool) -> Edge {
        Edge {
            from: from.into(),
            to: to.into(),
            dev,
        }
    }

    #[test]
    fn each_crate_sits_one_row_above_its_highest_dependency() {
        let names: Vec<String> = ["a", "b", "c", "t"].iter().map(|s| s.to_string()).collect();
        let edges = vec![
            edge("b", "a", false),
            edge("c", "b", false),
            edge("c", "a", false),
            edge("a", "t", true),
        ];
        let r = rows(&names, &edges);
        assert_eq!((r["t"], r["a"], r["b"], r["c"]), (0, 1, 2, 3));
        // An application (nothing depends on it) sits in the top row.
        let with_app = [names.clone(), vec!["app".to_string()]].concat();
        let mut e2 = edges.clone();
        e2.push(edge("app", "a", false));
        assert_eq!(rows(&with_app, &e2)["app"], 3);
        let s = svg(&names, &edges);
        assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
        // c -> a is implied by c -> b -> a.
        assert_eq!(s.matches("<polyline").count(), 3);
        assert!(!s.contains("<title>c -> a</title>"));
        assert!(s.contains("<title>a -> t (dev)</title>"));
        assert!(s.contains("<title>c -> b</title>"));
    }

    #[test]
    fn the_checked_in_picture_is_current() {
        let (names, edges) = graph().unwrap();
        assert!(names.iter().any(|n| n == "zd-scenario"), "{names:?}");
        let old = std::fs::read_to_string(picture_path()).unwrap();
        assert!(
            old == svg(&names, &edges),
            "docs/img/crates.svg is stale: run cargo xtask crate-graph"
        );
    }
}
