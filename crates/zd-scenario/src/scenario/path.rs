//! The `[path]` table built into a desired path, with the checks a path
//! must pass before anything runs (aliasing, waypoint shape and coverage).

use std::path::Path;

use anyhow::{anyhow, bail, Result};
use nalgebra::{Matrix3, Rotation3, Vector3};
use zd_control::path::{
    Circle, Clover, CylinderRose, DesiredPath, FixedOrientation, Line, Lissajous, Waypoints,
};
use zd_kinematics::Task;

use super::schema::PathSpec;

/// A periodic path must be sampled at least 20 times a period.
pub(super) fn check_aliasing(path: &dyn DesiredPath, taus: &[f64]) -> Result<()> {
    let Some(period) = path.period() else {
        return Ok(());
    };
    if let Some(t) = taus.iter().find(|&&t| period < 20.0 * t) {
        bail!(
            "tau = {t:e} s samples the {} path's period of {period:e} s fewer than 20 times: the samples alias; use tau <= {:e} s",
            path.name(),
            period / 20.0
        );
    }
    Ok(())
}

/// The `file` of a waypoints path, read and checked.
fn waypoints(p: &PathSpec, dir: &Path, task: Task, duration: f64) -> Result<Waypoints> {
    let file = p
        .file
        .as_deref()
        .ok_or_else(|| anyhow!("path.file is required for kind = \"waypoints\""))?;
    let w = Waypoints::from_csv_file(&dir.join(file)).map_err(|e| anyhow!("{e}"))?;
    check_waypoints(&w, task, duration)?;
    Ok(w)
}

/// Waypoints for a 3-D task need z, and must cover `[0, duration]`.
fn check_waypoints(w: &Waypoints, task: Task, duration: f64) -> Result<()> {
    if task.position_dim() == 3 && w.dimension() == 2 {
        bail!(
            "path.file: the rows are t,x,y without z, but the {} task is 3-D: give t,x,y,z",
            task.name()
        );
    }
    let (first, last) = w.time_range();
    if first > 0.0 || last < duration {
        bail!(
            "path.file: the waypoints run from t = {first} s to t = {last} s, but the run needs [0, {duration}] s"
        );
    }
    Ok(())
}

fn vec3(field: &str, v: &[f64], task: Task) -> Result<Vector3<f64>> {
    let ok_len = if task == Task::Planar {
        v.len() == 2 || v.len() == 3
    } else {
        v.len() == 3
    };
    if !ok_len {
        bail!(
            "path.{field}: needs {} values, got {}",
            if task == Task::Planar { "2 or 3" } else { "3" },
            v.len()
        );
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        bail!("path.{field}[{i}] is not finite");
    }
    Ok(Vector3::new(v[0], v[1], v.get(2).copied().unwrap_or(0.0)))
}

fn need(field: &str, v: Option<f64>) -> Result<f64> {
    v.ok_or_else(|| anyhow!("path.{field} is required for this path kind"))
}

fn pair(field: &str, v: &Option<Vec<f64>>) -> Result<[f64; 2]> {
    match v {
        Some(v) if v.len() == 2 => Ok([v[0], v[1]]),
        Some(v) => bail!("path.{field}: needs 2 values, got {}", v.len()),
        None => bail!("path.{field} is required for kind = \"lissajous\""),
    }
}

/// The desired path and whether its velocity is known: the translational
/// path, with (pose tasks) the held orientation.
pub(super) fn build_path(
    p: &PathSpec,
    dir: &Path,
    (task, duration): (Task, f64),
    start: Vector3<f64>,
    start_rotation: Matrix3<f64>,
    stewart: bool,
) -> Result<(Box<dyn DesiredPath>, bool)> {
    let translational = translational(p, dir, (task, duration), start)?;
    let known = translational.velocity_known();
    if task != Task::Pose {
        if p.rpy.is_some() {
            bail!("path.rpy: only pose tasks have an orientation");
        }
        return Ok((translational, known));
    }
    let rotation = match &p.rpy {
        // A platform holds R_d = I unless told otherwise (Example 2); an arm its start orientation.
        None if stewart => Matrix3::identity(),
        None => start_rotation,
        Some(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
            *Rotation3::from_euler_angles(v[0], v[1], v[2]).matrix()
        }
        Some(_) => bail!("path.rpy: needs 3 finite values (roll, pitch, yaw in rad)"),
    };
    Ok((
        Box::new(FixedOrientation {
            path: translational,
            rotation,
        }),
        known,
    ))
}

/// The `[path]` table's curve, through the tip's start unless centred.
fn translational(
    p: &PathSpec,
    dir: &Path,
    (task, duration): (Task, f64),
    start: Vector3<f64>,
) -> Result<Box<dyn DesiredPath>> {
    let start = if task == Task::Planar {
        Vector3::new(start.x, start.y, 0.0)
    } else {
        start
    };
    let center = p
        .center
        .as_deref()
        .map(|c| vec3("center", c, task))
        .transpose()?;
    let path_err = |e: zd_control::ControlError| anyhow!("{e}");
    let translational: Box<dyn DesiredPath> = match p.kind.as_str() {
        "circle" => {
            let (r, t) = (need("radius", p.radius)?, need("period", p.period)?);
            Box::new(
                match center {
                    Some(c) => Circle::new(c, r, t),
                    None => Circle::through(start, r, t),
                }
                .map_err(path_err)?,
            )
        }
        "clover" => {
            let (r, t) = (need("radius", p.radius)?, need("period", p.period)?);
            Box::new(
                match center {
                    Some(c) => Clover::new(c, r, t),
                    None => Clover::through(start, r, t),
                }
                .map_err(path_err)?,
            )
        }
        "lissajous" => {
            let (a, f) = (
                pair("amplitude", &p.amplitude)?,
                pair("frequency", &p.frequency)?,
            );
            let (phase, t) = (p.phase.unwrap_or(0.0), need("period", p.period)?);
            Box::new(
                match center {
                    Some(c) => Lissajous::new(c, a, f, phase, t),
                    None => Lissajous::through(start, a, f, phase, t),
                }
                .map_err(path_err)?,
            )
        }
        "line" => {
            let end = vec3(
                "end",
                p.end
                    .as_deref()
                    .ok_or_else(|| anyhow!("path.end is required for kind = \"line\""))?,
                task,
            )?;
            Box::new(Line::new(start, end, need("time", p.time)?).map_err(path_err)?)
        }
        "waypoints" => Box::new(waypoints(p, dir, task, duration)?),
        "cylinder-rose" => Box::new(
            CylinderRose::new(
                p.speed.unwrap_or(0.6),
                p.radius.unwrap_or(0.2),
                p.petals.unwrap_or(2.5),
                p.height.unwrap_or(1.0),
            )
            .map_err(path_err)?,
        ),
        other => bail!(
            "path.kind: {other:?} is not one of circle, clover, lissajous, line, waypoints, cylinder-rose"
        ),
    };
    Ok(translational)
}
