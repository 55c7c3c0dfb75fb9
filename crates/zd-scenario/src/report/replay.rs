//! The replay page of a scenario's runs (`zd track --html`,
//! docs/replay.md): each run kept at about [`Recorder::FRAMES`] instants,
//! the robot as the page draws it, in one document for `zd_replay::page`.

use anyhow::{anyhow, Result};
use serde_json::{json, Value};
use zd_control::run::TraceRow;

use super::track::Run;
use crate::scenario::{read_file, shown, Robot, Scenario};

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
/// last instant.
#[derive(Clone, Debug)]
pub struct Recorder {
    steps: usize,
    stride: usize,
    worst: f64,
    frames: Frames,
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
        }
    }

    /// Takes one instant of the run.
    pub fn push(&mut self, row: &TraceRow<'_>) {
        self.worst = self.worst.max(row.position_error);
        if !row.step.is_multiple_of(self.stride) && row.step < self.steps {
            return;
        }
        let f = &mut self.frames;
        f.t.push(row.time);
        f.q.push(row.input.iter().map(|&v| round(v, 1e7)).collect());
        f.p.push(vec3(&row.position));
        let m = &row.rotation;
        f.r.push(std::array::from_fn(|k| round(m[(k / 3, k % 3)], 1e7)));
        f.desired.push(vec3(&row.desired.position));
        f.error.push(significant(self.worst));
        self.worst = 0.0;
    }

    /// The frames kept.
    pub fn finish(self) -> Frames {
        self.frames
    }
}

fn vec3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [round(v.x, 1e7), round(v.y, 1e7), round(v.z, 1e7)]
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

/// The replay page of `scenario`'s `runs`, each with its frames.
///
/// # Errors
/// The URDF that cannot be read again, and a build without the viewer.
pub fn html(scenario: &Scenario, runs: &[(&Run, Frames)]) -> Result<String> {
    let title = format!("zd track {}", shown(&scenario.file));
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
            json!({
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
