//! Loading a chain from URDF text: [`filter`] keeps the kinematic part
//! (as ROS's parser would read it), urdf-rs parses that, and this module
//! validates the tree and extracts the base-to-tip chain.

mod filter;
mod inertia;
mod tree;

use tree::Tree;

use std::collections::HashMap;
use std::path::Path;

use nalgebra::Vector3;

use super::joint::{ChainJoint, JointKind, JointLimits};
use super::model::{ChainLink, SerialChain};
use crate::error::{KinematicsError, Result};
use crate::frame::Frame;

/// Which chain to extract from a URDF tree.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ChainSpec {
    /// Base link; default: the URDF's root link.
    pub base: Option<String>,
    /// Tip link; default: the one leaf below the base (an error lists the
    /// candidates when there are several).
    pub tip: Option<String>,
}

impl ChainSpec {
    /// A spec naming both ends.
    pub fn new(base: Option<&str>, tip: Option<&str>) -> Self {
        Self {
            base: base.map(str::to_string),
            tip: tip.map(str::to_string),
        }
    }
}

impl SerialChain {
    /// Loads the chain from a URDF file (meshes and `package://` paths are
    /// not needed and not read).
    ///
    /// # Errors
    /// [`KinematicsError::File`] when the file cannot be read or is larger
    /// than [`zd_core::FileCap::URDF`] (64 MiB), otherwise as
    /// [`SerialChain::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<Path>, spec: &ChainSpec) -> Result<Self> {
        let text = zd_core::read_text(path.as_ref(), zd_core::FileCap::URDF)
            .map_err(KinematicsError::File)?;
        Self::from_urdf_str(&text, spec)
    }

    /// Loads the chain from URDF text.
    ///
    /// # Errors
    /// A [`KinematicsError`] naming what is wrong and where: invalid XML,
    /// duplicate names, a missing link, a cycle, an ambiguous or unknown base
    /// or tip, a tip not below the base, a zero axis on a movable joint, a
    /// non-finite number, a floating or planar joint on the chain, or an
    /// unsupported mimic relation.
    pub fn from_urdf_str(text: &str, spec: &ChainSpec) -> Result<Self> {
        let kinematic = filter::kinematic_part(text)?;
        let robot = parse(&kinematic.xml)?;
        build(&robot, spec, &kinematic.inertials).map_err(|e| with_line(e, &kinematic))
    }
}

/// Puts the line of the joint or link an error names in front of it.
fn with_line(e: KinematicsError, k: &filter::Kinematic) -> KinematicsError {
    let line = match &e {
        KinematicsError::DuplicateLink { name } => k.link_lines.get(name),
        KinematicsError::DuplicateJoint { name }
        | KinematicsError::UnsupportedMimic { joint: name, .. }
        | KinematicsError::ZeroAxis { joint: name }
        | KinematicsError::NonFiniteValue { joint: name, .. }
        | KinematicsError::InvalidLimits { joint: name, .. }
        | KinematicsError::UnsupportedJoint { joint: name, .. }
        | KinematicsError::MissingLink { joint: name, .. } => k.joint_lines.get(name),
        _ => None,
    };
    match line {
        Some(&line) => KinematicsError::AtLine {
            line,
            error: Box::new(e),
        },
        None => e,
    }
}

fn parse(text: &str) -> Result<urdf_rs::Robot> {
    // The XML parsers underneath are third-party code: a panic there on some
    // malformed input must still reach the user as an error.
    let owned = text.to_string();
    let result = std::panic::catch_unwind(move || urdf_rs::read_from_string(&owned));
    match result {
        Ok(Ok(robot)) => Ok(robot),
        Ok(Err(e)) => Err(KinematicsError::Urdf {
            message: one_line(&e.to_string()),
        }),
        Err(_) => Err(KinematicsError::Urdf {
            message: "the XML parser failed on this input".into(),
        }),
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn finite3(v: &[f64; 3], joint: &str, field: &'static str) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(KinematicsError::NonFiniteValue {
            joint: joint.to_string(),
            field,
        })
    }
}

fn kind_name(kind: &urdf_rs::JointType) -> &'static str {
    match kind {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    }
}

fn build(
    robot: &urdf_rs::Robot,
    spec: &ChainSpec,
    inertials: &HashMap<String, filter::RawInertial>,
) -> Result<SerialChain> {
    let tree = Tree::new(robot)?;
    let base = tree.base(spec)?;
    let tip = tree.tip(spec, &base)?;
    let path = tree.path(&base, &tip);
    let mut warnings = Vec::new();
    let folded = fold(robot, &base, &path, &mut warnings)?;
    let mut joints = folded.joints;
    let movable: Vec<&urdf_rs::Joint> = path
        .iter()
        .map(|&ji| &robot.joints[ji])
        .filter(|j| j.joint_type != urdf_rs::JointType::Fixed)
        .collect();
    let context = MimicContext {
        all_joints: &tree.joints,
        base: &base,
        tip: &tip,
    };
    let (actuated, mimic_warnings) = resolve_mimics(&movable, &mut joints, &context)?;
    warnings.extend(mimic_warnings);
    let (bodies, inertia_error) =
        inertia::lump(robot, &path, &folded.links, joints.len(), inertials);
    Ok(SerialChain {
        name: robot.name.clone(),
        base,
        tip,
        joints,
        links: folded.links,
        tip_offset: folded.tip_offset,
        tool: Frame::identity(),
        tip_and_tool: folded.tip_offset,
        actuated,
        planar: None,
        warnings,
        bodies,
        inertia_error,
    }
    .with_fast_paths())
}

/// The chain's joints and links with fixed joints folded into the next
/// movable joint's origin (or into the tip offset after the last one).
struct Folded {
    joints: Vec<ChainJoint>,
    links: Vec<ChainLink>,
    tip_offset: Frame,
}

/// Walks the joints from base to tip, folding fixed joints and reading
/// each movable joint's kind, axis and limits.
fn fold(
    robot: &urdf_rs::Robot,
    base: &str,
    path: &[usize],
    warnings: &mut Vec<String>,
) -> Result<Folded> {
    let mut joints: Vec<ChainJoint> = Vec::new();
    let mut links = vec![ChainLink {
        name: base.to_string(),
        after_joint: None,
        offset: nalgebra::Isometry3::identity(),
        frame: Frame::identity(),
    }];
    let mut pending = Frame::identity();
    for &ji in path {
        let j = &robot.joints[ji];
        finite3(&j.origin.xyz.0, &j.name, "origin xyz")?;
        finite3(&j.origin.rpy.0, &j.name, "origin rpy")?;
        let origin = pending.compose(&Frame::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0));
        let Some(kind) = movable_kind(j)? else {
            pending = origin;
            links.push(ChainLink {
                name: j.child.link.clone(),
                after_joint: joints.len().checked_sub(1),
                offset: pending.to_isometry(),
                frame: pending,
            });
            continue;
        };
        let axis = unit_axis(j)?;
        let limits = limits_of(j, kind, warnings)?;
        joints.push(ChainJoint::new(j.name.clone(), kind, axis, origin, limits));
        links.push(ChainLink {
            name: j.child.link.clone(),
            after_joint: Some(joints.len() - 1),
            offset: nalgebra::Isometry3::identity(),
            frame: Frame::identity(),
        });
        pending = Frame::identity();
    }
    Ok(Folded {
        joints,
        links,
        tip_offset: pending,
    })
}

/// The kind of a movable joint, `None` for a fixed one; floating, planar
/// and spherical joints cannot be part of a serial chain.
fn movable_kind(j: &urdf_rs::Joint) -> Result<Option<JointKind>> {
    Ok(Some(match j.joint_type {
        urdf_rs::JointType::Fixed => return Ok(None),
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        ref other => {
            return Err(KinematicsError::UnsupportedJoint {
                joint: j.name.clone(),
                kind: kind_name(other).into(),
            })
        }
    }))
}

/// The joint's axis, normalised; a zero axis on a movable joint is an error.
fn unit_axis(j: &urdf_rs::Joint) -> Result<Vector3<f64>> {
    finite3(&j.axis.xyz.0, &j.name, "axis")?;
    let axis = Vector3::from(j.axis.xyz.0);
    let norm = axis.norm();
    if norm < 1e-12 {
        return Err(KinematicsError::ZeroAxis {
            joint: j.name.clone(),
        });
    }
    Ok(axis / norm)
}

/// What mimic resolution needs to know of the whole robot.
struct MimicContext<'a> {
    all_joints: &'a HashMap<&'a str, usize>,
    base: &'a str,
    tip: &'a str,
}

/// Assigns the actuated coordinates: a joint is actuated unless it mimics
/// a movable joint of the chain; a mimic of a joint off the chain (or of
/// none) is loaded as a joint of its own, with a warning, as urdfdom
/// loads it. Returns the actuated joints' indices and the warnings.
fn resolve_mimics(
    movable: &[&urdf_rs::Joint],
    joints: &mut [ChainJoint],
    c: &MimicContext<'_>,
) -> Result<(Vec<usize>, Vec<String>)> {
    let on_chain = |name: &str| movable.iter().position(|j| j.name == name);
    let source: Vec<Option<usize>> = movable
        .iter()
        .map(|j| j.mimic.as_ref().and_then(|m| on_chain(&m.joint)))
        .collect();
    let mut warnings = Vec::new();
    let mut actuated = Vec::new();
    for (i, j) in movable.iter().enumerate() {
        if source[i].is_some() {
            continue;
        }
        if let Some(m) = &j.mimic {
            let why = if c.all_joints.contains_key(m.joint.as_str()) {
                format!(
                    "which is not a movable joint of the chain from {:?} to {:?}",
                    c.base, c.tip
                )
            } else {
                "which does not exist".to_string()
            };
            warnings.push(format!(
                "joint {:?} mimics {:?}, {why}: it is loaded as an independent joint",
                j.name, m.joint
            ));
        }
        joints[i].coordinate = actuated.len();
        actuated.push(i);
    }
    for (i, j) in movable.iter().enumerate() {
        let (Some(src), Some(m)) = (source[i], &j.mimic) else {
            continue;
        };
        if source[src].is_some() {
            return Err(KinematicsError::UnsupportedMimic {
                joint: j.name.clone(),
                reason: format!("it mimics {:?}, which is itself a mimic joint (chains of mimics are not supported)", m.joint),
            });
        }
        let (multiplier, offset) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
        if !multiplier.is_finite() || !offset.is_finite() {
            return Err(KinematicsError::NonFiniteValue {
                joint: j.name.clone(),
                field: "mimic multiplier/offset",
            });
        }
        let coordinate = joints[src].coordinate;
        let cj = &mut joints[i];
        cj.coordinate = coordinate;
        cj.multiplier = multiplier;
        cj.offset = offset;
        cj.mimics = Some(m.joint.clone());
    }
    Ok((actuated, warnings))
}

fn limits_of(
    j: &urdf_rs::Joint,
    kind: JointKind,
    warnings: &mut Vec<String>,
) -> Result<JointLimits> {
    let l = &j.limit;
    // A NaN velocity is no number, not "no limit" (an absent limit is 0).
    for (v, field) in [
        (l.lower, "limit lower"),
        (l.upper, "limit upper"),
        (l.velocity, "limit velocity"),
    ] {
        if v.is_nan() {
            return Err(KinematicsError::NonFiniteValue {
                joint: j.name.clone(),
                field,
            });
        }
    }
    let velocity = (l.velocity.is_finite() && l.velocity > 0.0).then_some(l.velocity);
    let effort = (l.effort.is_finite() && l.effort > 0.0).then_some(l.effort);
    if kind == JointKind::Continuous {
        return Ok(JointLimits {
            lower: None,
            upper: None,
            velocity,
            effort,
        });
    }
    // urdf-rs fills an absent <limit> with zeros: lower == upper == 0 means
    // "no position limits given" (a joint locked at 0 is not a joint).
    if l.lower == 0.0 && l.upper == 0.0 {
        return Ok(JointLimits {
            lower: None,
            upper: None,
            velocity,
            effort,
        });
    }
    if l.lower > l.upper {
        // urdfdom loads such a joint, and simulators (pybullet) read it as
        // a joint without position limits: so does zd, with a warning.
        warnings.push(format!(
            "joint {:?} has lower limit {} above upper limit {}: read as no position limits",
            j.name, l.lower, l.upper
        ));
        return Ok(JointLimits {
            lower: None,
            upper: None,
            velocity,
            effort,
        });
    }
    Ok(JointLimits {
        lower: l.lower.is_finite().then_some(l.lower),
        upper: l.upper.is_finite().then_some(l.upper),
        velocity,
        effort,
    })
}
