//! The links' `<inertial>`s read as numbers and lumped into one body per
//! movable joint of the chain (the dynamics' input, `serial/dynamics.rs`).

use std::collections::HashMap;

use nalgebra::{Matrix3, Vector3};

use super::filter::RawInertial;
use crate::frame::Frame;
use crate::serial::model::ChainLink;
use crate::serial::BodyInertia;

/// One body per movable joint: the chain's links fixed to its frame and
/// every link below them off the chain (its joints held at 0); or why
/// there are none (a link's inertial that cannot be read, or no mass).
pub(super) fn lump(
    robot: &urdf_rs::Robot,
    path: &[usize],
    links: &[ChainLink],
    movable: usize,
    raw: &HashMap<String, RawInertial>,
) -> (Vec<BodyInertia>, Option<String>) {
    let mut bodies = vec![BodyInertia::default(); movable];
    let on_path: Vec<bool> = (0..robot.joints.len()).map(|j| path.contains(&j)).collect();
    for link in links {
        let Some(body) = link.after_joint else {
            continue;
        };
        // The link itself, then its subtrees off the chain.
        let mut stack = vec![(link.name.as_str(), link.frame)];
        while let Some((name, frame)) = stack.pop() {
            match inertial(name, raw) {
                Ok(Some(part)) => bodies[body] = bodies[body].plus(&part.moved(&frame.r, &frame.p)),
                Ok(None) => {}
                Err(message) => return (bodies, Some(message)),
            }
            let children = robot.joints.iter().enumerate();
            for (_, j) in children.filter(|(i, j)| !on_path[*i] && j.parent.link == name) {
                let origin = Frame::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0);
                stack.push((j.child.link.as_str(), frame.compose(&origin)));
            }
        }
    }
    let moved: Vec<&str> = links
        .iter()
        .filter(|l| l.after_joint.is_some())
        .map(|l| l.name.as_str())
        .collect();
    let error = bodies.iter().all(|b| b.mass == 0.0).then(|| {
        format!(
            "no link moved by the chain's joints has an <inertial> with mass (links {}: give each an <inertial> with its mass and inertia)",
            moved.join(", ")
        )
    });
    (bodies, error)
}

/// Link `name`'s inertial in its frame, `None` without one.
fn inertial(name: &str, raw: &HashMap<String, RawInertial>) -> Result<Option<BodyInertia>, String> {
    let Some(r) = raw.get(name) else {
        return Ok(None);
    };
    let at = |what: &str| format!("line {}: link {name:?}: <inertial> {what}", r.line);
    let number = |attrs: &[(String, String)], key: &str, default: Option<f64>| {
        match attrs.iter().find(|(k, _)| k == key) {
            Some((_, v)) => v.trim().parse::<f64>().ok().filter(|x| x.is_finite()),
            None => default,
        }
        .ok_or_else(|| at(&format!("{key} is missing or not a finite number")))
    };
    let triple = |key: &str| -> Result<[f64; 3], String> {
        let Some((_, v)) = r.origin.iter().find(|(k, _)| k == key) else {
            return Ok([0.0; 3]);
        };
        let x: Vec<f64> = v
            .split_whitespace()
            .filter_map(|s| s.parse().ok())
            .collect();
        match x.as_slice() {
            &[a, b, c] if x.iter().all(|v| v.is_finite()) => Ok([a, b, c]),
            _ => Err(at(&format!("origin {key} is not three finite numbers"))),
        }
    };
    let mass = number(&r.mass, "value", None)?;
    if mass < 0.0 {
        return Err(at("mass is negative"));
    }
    if mass == 0.0 {
        // No mass, no body: a rotational inertia without mass is not one
        // that matter can have (MuJoCo reads such a link so too).
        return Ok(None);
    }
    let i = |k: &str| number(&r.inertia, k, Some(0.0));
    let (xx, xy, xz, yy, yz, zz) = (
        i("ixx")?,
        i("ixy")?,
        i("ixz")?,
        i("iyy")?,
        i("iyz")?,
        i("izz")?,
    );
    let about_com = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
    let origin = Frame::from_xyz_rpy(triple("xyz")?, triple("rpy")?);
    let in_com = BodyInertia::from_com(mass, Vector3::zeros(), about_com);
    Ok(Some(in_com.moved(&origin.r, &origin.p)))
}
