//! The collision part of a URDF document: each link's `<collision>`
//! elements (origin and geometry) and each joint's parent, child and
//! origin, read in one pass of quick-xml. The kinematic chain itself comes
//! from zd-kinematics; this pass reads only what it leaves out.

use std::collections::HashMap;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::error::{CollisionError, Result};
use crate::geometry::Geometry;

/// One `<collision>` element of a link.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkCollision {
    /// Its `<origin>` in the link's frame.
    pub origin: Isometry3<f64>,
    /// Its geometry.
    pub geometry: Geometry,
    /// Its line in the URDF.
    pub line: usize,
}

/// A joint as the tree of links sees it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TreeJoint {
    pub parent: String,
    pub origin: Isometry3<f64>,
}

/// What a URDF says of collisions.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct UrdfCollisions {
    /// Per link, its collision elements (possibly none).
    pub links: HashMap<String, Vec<LinkCollision>>,
    /// Per child link, the joint that carries it.
    pub joints: HashMap<String, TreeJoint>,
}

#[derive(Default)]
struct Open {
    link: Option<String>,
    collision: Option<(Isometry3<f64>, Option<Geometry>, usize)>,
    joint: Option<(Option<String>, Option<String>, Isometry3<f64>)>,
}

/// Reads the collision elements and the joint tree of URDF `text`.
///
/// # Errors
/// [`CollisionError::Xml`] for text that is not XML, or a collision
/// element whose numbers cannot be read (the line named).
pub(crate) fn read(text: &str) -> Result<UrdfCollisions> {
    let mut reader = Reader::from_str(text);
    let mut out = UrdfCollisions::default();
    let mut stack: Vec<String> = Vec::new();
    let mut open = Open::default();
    loop {
        let at = reader.buffer_position() as usize;
        let event = reader
            .read_event()
            .map_err(|e| xml(text, at, &e.to_string()))?;
        match &event {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                element(&stack, &name, e, text, at, &mut open)?;
                if matches!(event, Event::Start(_)) {
                    stack.push(name);
                } else {
                    close(&name, &mut open, &mut out);
                }
            }
            Event::End(_) => {
                if let Some(name) = stack.pop() {
                    close(&name, &mut open, &mut out);
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(out)
}

fn element(
    stack: &[String],
    name: &str,
    e: &BytesStart<'_>,
    text: &str,
    at: usize,
    open: &mut Open,
) -> Result<()> {
    let parent = stack.last().map(String::as_str);
    let attr = |key: &str| attribute(e, key);
    let line = line_of(text, at);
    match (stack.len(), parent, name) {
        (1, Some("robot"), "link") => open.link = attr("name"),
        (1, Some("robot"), "joint") => open.joint = Some((None, None, Isometry3::identity())),
        (2, Some("link"), "collision") => {
            open.collision = Some((Isometry3::identity(), None, line))
        }
        (3, Some("collision"), "origin") => {
            if let Some(c) = open.collision.as_mut() {
                c.0 = origin(e).map_err(|m| xml(text, at, &m))?;
            }
        }
        (4, Some("geometry"), shape) if stack[2] == "collision" => {
            if let Some(c) = open.collision.as_mut() {
                c.1 = Some(geometry(shape, e).map_err(|m| xml(text, at, &m))?);
            }
        }
        (2, Some("joint"), child) => {
            if let Some(j) = open.joint.as_mut() {
                match child {
                    "parent" => j.0 = attr("link"),
                    "child" => j.1 = attr("link"),
                    "origin" => j.2 = origin(e).map_err(|m| xml(text, at, &m))?,
                    _ => {}
                }
            }
        }
        _ => {}
    }
    Ok(())
}

fn close(name: &str, open: &mut Open, out: &mut UrdfCollisions) {
    match name {
        "collision" => {
            if let (Some(link), Some((origin, Some(geometry), line))) =
                (open.link.as_ref(), open.collision.take())
            {
                out.links
                    .entry(link.clone())
                    .or_default()
                    .push(LinkCollision {
                        origin,
                        geometry,
                        line,
                    });
            }
        }
        "link" => {
            if let Some(link) = open.link.take() {
                out.links.entry(link).or_default();
            }
        }
        "joint" => {
            if let Some((Some(parent), Some(child), origin)) = open.joint.take() {
                out.joints.insert(child, TreeJoint { parent, origin });
            }
        }
        _ => {}
    }
}

fn attribute(e: &BytesStart<'_>, key: &str) -> Option<String> {
    e.attributes()
        .flatten()
        .find(|a| a.key.as_ref() == key.as_bytes())
        .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
}

fn numbers(
    e: &BytesStart<'_>,
    key: &str,
    len: usize,
) -> std::result::Result<Option<Vec<f64>>, String> {
    let Some(v) = attribute(e, key) else {
        return Ok(None);
    };
    let parsed: std::result::Result<Vec<f64>, _> = v.split_whitespace().map(str::parse).collect();
    match parsed {
        Ok(p) if p.len() == len && p.iter().all(|x| x.is_finite()) => Ok(Some(p)),
        _ => Err(format!("{key}=\"{v}\" is not {len} finite numbers")),
    }
}

fn origin(e: &BytesStart<'_>) -> std::result::Result<Isometry3<f64>, String> {
    let xyz = numbers(e, "xyz", 3)?.unwrap_or_else(|| vec![0.0; 3]);
    let rpy = numbers(e, "rpy", 3)?.unwrap_or_else(|| vec![0.0; 3]);
    Ok(Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    ))
}

fn geometry(shape: &str, e: &BytesStart<'_>) -> std::result::Result<Geometry, String> {
    let one = |key: &str| -> std::result::Result<f64, String> {
        numbers(e, key, 1)?
            .map(|v| v[0])
            .ok_or_else(|| format!("<{shape}> has no {key}"))
    };
    Ok(match shape {
        "box" => {
            let s = numbers(e, "size", 3)?.ok_or("<box> has no size")?;
            Geometry::Box {
                size: [s[0], s[1], s[2]],
            }
        }
        "sphere" => Geometry::Sphere {
            radius: one("radius")?,
        },
        "cylinder" => Geometry::Cylinder {
            radius: one("radius")?,
            length: one("length")?,
        },
        "capsule" => Geometry::Capsule {
            radius: one("radius")?,
            length: one("length")?,
        },
        "mesh" => {
            let filename = attribute(e, "filename").ok_or("<mesh> has no filename")?;
            let scale = match numbers(e, "scale", 3)? {
                Some(s) => [s[0], s[1], s[2]],
                None => [1.0; 3],
            };
            Geometry::Mesh { filename, scale }
        }
        other => return Err(format!("unknown collision geometry <{other}>")),
    })
}

fn xml(text: &str, at: usize, message: &str) -> CollisionError {
    CollisionError::Xml {
        file: "URDF".into(),
        message: format!("line {}: {message}", line_of(text, at)),
    }
}

fn line_of(text: &str, at: usize) -> usize {
    text.as_bytes()[..at.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}
