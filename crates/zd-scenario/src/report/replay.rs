//! The replay page of a scenario's runs (`zd track --html`,
//! docs/replay.md): each run kept at about [`Recorder::FRAMES`] instants,
//! the robot as the page draws it, in one document for `zd_replay::page`.

use anyhow::{anyhow, Result};
use serde_json::{json, Value};
use zd_control::run::TraceRow;

use super::track::Run;
use crate::scenario::{read_file, Robot, Scenario};

/// One run's instants for its replay.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frames {
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    p: Vec<[f64; 3]>,
    r: Vec<[f64; 9]>,
    desired: Vec<[f64; 3]>,
    error: Vec<f64>,
}

/// Keeps every `stride`-th instant of a run, with the largest error of the
/// instants it stands for (so a spike between two frames shows), and the
/// run's last instant (the planned last, or the one it stopped at).
#[derive(Clone, Debug)]
pub struct Recorder {
    steps: usize,
    stride: usize,
    worst: f64,
    frames: Frames,
    /// The latest instant, in buffers reused from step to step.
    last: Frame,
    /// Whether `last` is not among the frames kept (the run may stop there).
    held: bool,
}

/// One instant as the page keeps it.
#[derive(Clone, Debug, Default)]
struct Frame {
    t: f64,
    q: Vec<f64>,
    p: [f64; 3],
    r: [f64; 9],
    desired: [f64; 3],
    error: f64,
}

impl Frame {
    /// `row`, with `error` for its error, over the previous instant.
    fn set(&mut self, row: &TraceRow<'_>, error: f64) {
        self.t = row.time;
        // Joints to 1e-9 rad: the tip of a 1 km arm within a few µm.
        self.q.clear();
        self.q.extend(row.input.iter().map(|&v| round(v, 1e9)));
        self.p = vec3(&row.position);
        let m = &row.rotation;
        self.r = std::array::from_fn(|k| round(m[(k / 3, k % 3)], 1e7));
        self.desired = vec3(&row.desired.position);
        self.error = significant(error);
    }
}

impl Recorder {
    /// Frames a run keeps (more than a screen's pixels across).
    pub const FRAMES: f64 = 2000.0;

    /// For a run of `duration` s at `tau`.
    pub fn new(duration: f64, tau: f64) -> Self {
        let steps = (duration / tau).round().max(0.0);
        Self {
            steps: steps as usize,
            stride: ((steps / Self::FRAMES).ceil() as usize).max(1),
            worst: 0.0,
            frames: Frames::default(),
            last: Frame::default(),
            held: false,
        }
    }

    /// Takes one instant of the run.
    pub fn push(&mut self, row: &TraceRow<'_>) {
        self.worst = self.worst.max(row.position_error);
        self.last.set(row, self.worst);
        self.held = !(row.step.is_multiple_of(self.stride) || row.step >= self.steps);
        if !self.held {
            self.frames.push(&self.last);
            self.worst = 0.0;
        }
    }

    /// The frames kept, the run's last instant among them.
    pub fn finish(mut self) -> Frames {
        if self.held {
            self.frames.push(&self.last);
        }
        self.frames
    }
}

impl Frames {
    fn push(&mut self, f: &Frame) {
        self.t.push(f.t);
        self.q.push(f.q.clone());
        self.p.push(f.p);
        self.r.push(f.r);
        self.desired.push(f.desired);
        self.error.push(f.error);
    }
}

fn vec3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [round(v.x, 1e9), round(v.y, 1e9), round(v.z, 1e9)]
}

/// `v` to a multiple of `1 / per` (what the page can show, and a smaller
/// file).
fn round(v: f64, per: f64) -> f64 {
    (v * per).round() / per
}

/// `v` to four significant digits.
fn significant(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(3 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

/// Refuses a page's path whose name does not end in `.html` or `.htm` (a
/// plot's or a CSV's name given by mistake), before anything runs.
///
/// # Errors
/// The path, named with `flag`.
pub fn check_page_path(flag: &str, path: &std::path::Path) -> Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("html" | "htm") => Ok(()),
        _ => Err(anyhow!(
            "{flag}: {} is not a page's name: a replay page is written as FILE.html",
            crate::scenario::shown(path)
        )),
    }
}

/// The replay page of `scenario`'s `runs`, each with its frames.
///
/// # Errors
/// The URDF that cannot be read again, and a build without the viewer.
pub fn html(scenario: &Scenario, runs: &[(&Run, Frames)]) -> Result<String> {
    let title = format!("zd track {}", scenario.file.display());
    // A platform is drawn at its pose; an arm's tip where its joints put it.
    let stewart = matches!(scenario.robot, Robot::Stewart { .. });
    let data = json!({
        "title": title,
        "robot": robot(scenario)?,
        "obstacles": obstacles(scenario),
        "runs": runs.iter().map(|(run, frames)| run_json(run, frames, stewart)).collect::<Vec<_>>(),
    });
    zd_replay::page(&title, &data).map_err(|e| anyhow!("--html: {e}"))
}

/// The robot as the page draws it: a URDF and the chain's ends, or a
/// Stewart platform's anchors; the inputs' names and limits.
fn robot(scenario: &Scenario) -> Result<Value> {
    Ok(match &scenario.robot {
        Robot::Serial { chain, urdf, .. } => {
            let text = read_file(urdf, zd_core::FileCap::URDF, "URDF")?;
            let limits = chain.joint_limits();
            let package_path = scenario
                .collision
                .as_ref()
                .map_or_else(Vec::new, |m| m.config().package_path.clone());
            let (geometry, meshes, note) = meshes(&text, urdf, &package_path);
            json!({
                "geometry": geometry,
                "meshes": meshes,
                "meshes_note": note,
                "kind": "serial",
                "urdf": text,
                "base": chain.base_link(),
                "tip": chain.tip_link(),
                "joints": chain.joint_names(),
                "lower": limits.iter().map(|l| l.lower).collect::<Vec<_>>(),
                "upper": limits.iter().map(|l| l.upper).collect::<Vec<_>>(),
            })
        }
        Robot::Stewart { geometry, .. } => {
            let points = |a: &[nalgebra::Vector3<f64>; 6]| {
                a.iter().map(|v| [v.x, v.y, v.z]).collect::<Vec<_>>()
            };
            let legs = geometry.leg_limits();
            let lower = [legs.map(|l| l.min); 6];
            let upper = [legs.map(|l| l.max); 6];
            json!({
                "kind": "stewart",
                "base_anchors": points(geometry.base_anchors()),
                "platform_anchors": points(geometry.platform_anchors()),
                "lower": lower,
                "upper": upper,
            })
        }
    })
}

/// The most mesh bytes a page embeds (before base64): a URDF whose
/// visual meshes are larger is drawn from its collision geometry.
const MESH_BYTES: u64 = 3 << 20;

/// The meshes the page draws, each file (as the URDF names it) with its
/// format and bytes (base64): the visual ones where they are all found and
/// fit in [`MESH_BYTES`], else the collision ones, else none; a note of
/// what was left out.
fn meshes(
    text: &str,
    urdf: &std::path::Path,
    package_path: &[std::path::PathBuf],
) -> (&'static str, Value, Option<String>) {
    let files = zd_collision::MeshFiles::new(Some(urdf), package_path);
    let mut notes = Vec::new();
    for kind in ["visual", "collision"] {
        let names = mesh_names(text, kind);
        let mut found = Vec::new();
        for name in &names {
            match resolve(&files, urdf, name) {
                Some(path) => found.push((name.clone(), path)),
                None => notes.push(format!("{kind} mesh {name:?} not found")),
            }
        }
        let bytes: u64 = found
            .iter()
            .filter_map(|(_, p)| std::fs::metadata(p).ok())
            .map(|m| m.len())
            .sum();
        if found.len() < names.len() {
            continue;
        }
        if bytes > MESH_BYTES {
            notes.push(format!(
                "{kind} meshes of {:.1} MB, more than a page holds ({} MB)",
                bytes as f64 / 1e6,
                MESH_BYTES >> 20
            ));
            continue;
        }
        let embedded: serde_json::Map<String, Value> = found
            .iter()
            .filter_map(|(name, path)| {
                let bytes = std::fs::read(path).ok()?;
                let format = path.extension()?.to_str()?.to_ascii_lowercase();
                use base64::Engine as _;
                let data = base64::engine::general_purpose::STANDARD.encode(bytes);
                Some((name.clone(), json!({ "format": format, "base64": data })))
            })
            .collect();
        let note = (!notes.is_empty()).then(|| notes.join("; "));
        return (kind, Value::Object(embedded), note);
    }
    ("none", json!({}), Some(notes.join("; ")))
}

/// The mesh files named inside the URDF's `<visual>` (or `<collision>`)
/// elements, in order, each once.
fn mesh_names(text: &str, kind: &str) -> Vec<String> {
    let (open, close) = (format!("<{kind}"), format!("</{kind}>"));
    let mut names: Vec<String> = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find(&open) {
        let body = &rest[at..];
        let end = body.find(&close).unwrap_or(body.len());
        let mut part = &body[..end];
        // Each `<mesh …>` tag's filename (a texture's is not a mesh).
        while let Some(m) = part.find("<mesh") {
            let tag = &part[m..];
            let tag = &tag[..tag.find('>').unwrap_or(tag.len())];
            if let Some(f) = tag.find("filename=") {
                let after = &tag[f + "filename=".len()..];
                let quote = after.chars().next().unwrap_or('"');
                let value = after[1..].split(quote).next().unwrap_or("");
                let value = value
                    .replace("&amp;", "&")
                    .replace("&quot;", "\"")
                    .replace("&apos;", "'");
                if !names.contains(&value) {
                    names.push(value);
                }
            }
            part = &part[m + "<mesh".len()..];
        }
        rest = &body[end.max(1)..];
    }
    names
}

/// A mesh's file: as the collision model finds it, or for `package://P/R`
/// the first of `A/P/R` and `A/R` over the URDF's folder `A` and its
/// ancestors (a package laid out around its URDF).
fn resolve(
    files: &zd_collision::MeshFiles,
    urdf: &std::path::Path,
    name: &str,
) -> Option<std::path::PathBuf> {
    if let Some(path) = files.resolve(name) {
        return Some(path);
    }
    let rest = name.strip_prefix("package://")?;
    let inside = rest.split_once('/').map_or(rest, |(_, r)| r);
    let dir = std::path::absolute(urdf).ok()?;
    dir.ancestors()
        .skip(1)
        .flat_map(|a| [a.join(rest), a.join(inside)])
        .find(|p| p.is_file())
}

/// The obstacles: each one's name, shape and starting pose, and for one
/// that moves, its origin sampled over the run (the page takes the nearest
/// sample to a frame's time).
fn obstacles(scenario: &Scenario) -> Vec<Value> {
    let Some(model) = &scenario.collision else {
        return Vec::new();
    };
    let samples = 500;
    model
        .obstacles()
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let (t, q) = (o.pose.translation.vector, o.pose.rotation);
            let mut shape = geometry_json(&o.geometry);
            shape["name"] = json!(o.name);
            shape["xyz"] = json!([t.x, t.y, t.z]);
            shape["quaternion"] = json!([q.i, q.j, q.k, q.w]);
            if let Some((_, path)) = scenario.obstacle_paths.iter().find(|(k, _)| *k == i) {
                let times: Vec<f64> = (0..=samples)
                    .map(|k| scenario.duration * k as f64 / samples as f64)
                    .collect();
                let at: Vec<[f64; 3]> = times
                    .iter()
                    .map(|&t| vec3(&path.sample(t).position))
                    .collect();
                shape["path"] = json!({ "t": times, "xyz": at });
            }
            shape
        })
        .collect()
}

/// A shape as the page draws it (a mesh by its file's name only: not drawn).
fn geometry_json(g: &zd_collision::Geometry) -> Value {
    use zd_collision::Geometry as G;
    match g {
        G::Box { size } => json!({ "shape": "box", "size": size }),
        G::Sphere { radius } => json!({ "shape": "sphere", "radius": radius }),
        G::Cylinder { radius, length } => {
            json!({ "shape": "cylinder", "radius": radius, "length": length })
        }
        G::Capsule { radius, length } => {
            json!({ "shape": "capsule", "radius": radius, "length": length })
        }
        G::Mesh { filename, .. } => json!({ "shape": "mesh", "filename": filename }),
    }
}

fn run_json(run: &Run, f: &Frames, rotations: bool) -> Value {
    let rotations = if rotations { json!(f.r) } else { Value::Null };
    json!({
        "label": format!("{} at tau = {} s", run.algorithm, run.tau),
        "algorithm": run.algorithm,
        "tau": run.tau,
        "verdict": run.verdict().name(),
        "warnings": run.warnings(),
        "t": f.t,
        "q": f.q,
        "p": f.p,
        "R": rotations,
        "desired": f.desired,
        "error": f.error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_kept_to_what_the_page_shows() {
        assert_eq!(significant(1.23456e-13), 1.235e-13);
        assert_eq!(significant(0.0), 0.0);
        assert_eq!(round(0.123456789, 1e7), 0.1234568);
        let r = Recorder::new(600.0, 0.001);
        assert_eq!(r.stride, 300);
    }
}
