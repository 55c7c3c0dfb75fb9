//! The `[path]` table built into a desired path, with the checks a path
//! must pass before anything runs (aliasing, waypoint shape and coverage).

use std::path::Path;

use anyhow::{anyhow, bail, Result};
use nalgebra::{Matrix3, Rotation3, Vector3};
use zd_control::path::{DesiredPath, FixedOrientation, PathOrigin, PathSpec, Waypoints};
use zd_kinematics::Task;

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

/// An obstacle's `[obstacles.path]`: its curve through `start` (the
/// obstacle's `xyz`) unless centred, 3-D, covering the run.
pub(super) fn obstacle_path(
    p: &PathSpec,
    dir: &Path,
    duration: f64,
    start: Vector3<f64>,
) -> Result<std::sync::Arc<dyn DesiredPath>> {
    if p.rpy.is_some() {
        bail!("path.rpy: an obstacle's path moves its origin only (its turn is rpy)");
    }
    Ok(translational(p, dir, (Task::Position, duration), start)?.into())
}

/// The `[path]` table's curve, through the tip's start unless centred;
/// waypoints are checked against the task and the run's duration.
fn translational(
    p: &PathSpec,
    dir: &Path,
    (task, duration): (Task, f64),
    start: Vector3<f64>,
) -> Result<Box<dyn DesiredPath>> {
    let origin = PathOrigin {
        start: Some(start),
        planar: task == Task::Planar,
        dir,
    };
    if p.kind == "waypoints" {
        let w = p.waypoints(origin).map_err(|e| anyhow!("{e}"))?;
        check_waypoints(&w, task, duration)?;
        return Ok(Box::new(w));
    }
    p.curve(origin).map_err(|e| anyhow!("{e}"))
}
