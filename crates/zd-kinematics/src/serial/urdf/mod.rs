//! Loading a chain from URDF text: [`filter`] keeps the kinematic part
//! (as ROS's parser would read it), urdf-rs parses that, and this module
//! validates the tree and extracts the base-to-tip chain.

mod filter;

use std::collections::HashMap;
use std::path::Path;

use nalgebra::Vector3;

use super::model::{ChainJoint, ChainLink, JointKind, JointLimits, SerialChain};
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
    /// [`KinematicsError::Io`] when the file cannot be read, otherwise as
    /// [`SerialChain::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<Path>, spec: &ChainSpec) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| KinematicsError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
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
        build(&robot, spec).map_err(|e| with_line(e, &kinematic))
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

fn build(robot: &urdf_rs::Robot, spec: &ChainSpec) -> Result<SerialChain> {
    if robot.links.is_empty() {
        return Err(KinematicsError::Urdf {
            message: "the robot has no <link> elements".into(),
        });
    }
    let mut warnings = Vec::new();
    // Names unique; every joint refers to existing links; tree structure.
    let mut links: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if links.insert(l.name.as_str(), i).is_some() {
            return Err(KinematicsError::DuplicateLink {
                name: l.name.clone(),
            });
        }
    }
    let mut joint_names: HashMap<&str, usize> = HashMap::new();
    let mut parent_joint: HashMap<&str, usize> = HashMap::new();
    for (i, j) in robot.joints.iter().enumerate() {
        if joint_names.insert(j.name.as_str(), i).is_some() {
            return Err(KinematicsError::DuplicateJoint {
                name: j.name.clone(),
            });
        }
        for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !links.contains_key(link.as_str()) {
                return Err(KinematicsError::MissingLink {
                    joint: j.name.clone(),
                    role,
                    link: link.clone(),
                });
            }
        }
        if let Some(&other) = parent_joint.get(j.child.link.as_str()) {
            return Err(KinematicsError::MultipleParents {
                link: j.child.link.clone(),
                first: robot.joints[other].name.clone(),
                second: j.name.clone(),
            });
        }
        parent_joint.insert(j.child.link.as_str(), i);
    }
    // Cycles: walking up from any link must end at a root within #links steps.
    for l in &robot.links {
        let mut at = l.name.as_str();
        let mut steps = 0;
        while let Some(&j) = parent_joint.get(at) {
            at = robot.joints[j].parent.link.as_str();
            steps += 1;
            if steps > robot.links.len() {
                return Err(KinematicsError::Cycle {
                    link: l.name.clone(),
                });
            }
        }
    }
    let base = match &spec.base {
        Some(b) => {
            if !links.contains_key(b.as_str()) {
                return Err(KinematicsError::UnknownLink { name: b.clone() });
            }
            b.clone()
        }
        None => {
            let roots: Vec<String> = robot
                .links
                .iter()
                .filter(|l| !parent_joint.contains_key(l.name.as_str()))
                .map(|l| l.name.clone())
                .collect();
            if roots.len() != 1 {
                return Err(KinematicsError::AmbiguousRoot { roots });
            }
            roots[0].clone()
        }
    };
    let is_below = |link: &str, ancestor: &str| -> bool {
        let mut at = link;
        loop {
            if at == ancestor {
                return true;
            }
            match parent_joint.get(at) {
                Some(&j) => at = robot.joints[j].parent.link.as_str(),
                None => return false,
            }
        }
    };
    let tip = match &spec.tip {
        Some(t) => {
            if !links.contains_key(t.as_str()) {
                return Err(KinematicsError::UnknownLink { name: t.clone() });
            }
            t.clone()
        }
        None => {
            let has_child: std::collections::HashSet<&str> = robot
                .joints
                .iter()
                .map(|j| j.parent.link.as_str())
                .collect();
            let leaves: Vec<String> = robot
                .links
                .iter()
                .filter(|l| {
                    !has_child.contains(l.name.as_str())
                        && l.name != base
                        && is_below(&l.name, &base)
                })
                .map(|l| l.name.clone())
                .collect();
            if leaves.is_empty() && !has_child.contains(base.as_str()) {
                // Nothing below the base (a one-link object): a chain
                // without joints, as the tree is.
                base.clone()
            } else if leaves.len() != 1 {
                return Err(KinematicsError::AmbiguousTip {
                    base: base.clone(),
                    candidates: leaves,
                });
            } else {
                leaves[0].clone()
            }
        }
    };
    if !is_below(&tip, &base) {
        return Err(KinematicsError::TipNotBelowBase { base, tip });
    }
    // The joints from base to tip, in order.
    let mut path = Vec::new();
    let mut at = tip.as_str();
    while at != base {
        let j = parent_joint[at];
        path.push(j);
        at = robot.joints[j].parent.link.as_str();
    }
    path.reverse();

    let mut joints: Vec<ChainJoint> = Vec::new();
    let mut chain_links = vec![ChainLink {
        name: base.clone(),
        after_joint: None,
        offset: nalgebra::Isometry3::identity(),
        frame: Frame::identity(),
    }];
    let mut pending = Frame::identity();
    for &ji in &path {
        let j = &robot.joints[ji];
        finite3(&j.origin.xyz.0, &j.name, "origin xyz")?;
        finite3(&j.origin.rpy.0, &j.name, "origin rpy")?;
        let origin = pending.compose(&Frame::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0));
        let kind = match j.joint_type {
            urdf_rs::JointType::Fixed => {
                pending = origin;
                chain_links.push(ChainLink {
                    name: j.child.link.clone(),
                    after_joint: joints.len().checked_sub(1),
                    offset: pending.to_isometry(),
                    frame: pending,
                });
                continue;
            }
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            ref other => {
                return Err(KinematicsError::UnsupportedJoint {
                    joint: j.name.clone(),
                    kind: kind_name(other).into(),
                })
            }
        };
        finite3(&j.axis.xyz.0, &j.name, "axis")?;
        let axis = Vector3::from(j.axis.xyz.0);
        let norm = axis.norm();
        if norm < 1e-12 {
            return Err(KinematicsError::ZeroAxis {
                joint: j.name.clone(),
            });
        }
        let limits = limits_of(j, kind, &mut warnings)?;
        joints.push(ChainJoint::new(
            j.name.clone(),
            kind,
            axis / norm,
            origin,
            limits,
        ));
        chain_links.push(ChainLink {
            name: j.child.link.clone(),
            after_joint: Some(joints.len() - 1),
            offset: nalgebra::Isometry3::identity(),
            frame: Frame::identity(),
        });
        pending = Frame::identity();
    }
    let movable: Vec<&urdf_rs::Joint> = path
        .iter()
        .map(|&ji| &robot.joints[ji])
        .filter(|j| j.joint_type != urdf_rs::JointType::Fixed)
        .collect();
    let context = MimicContext {
        all_joints: &joint_names,
        base: &base,
        tip: &tip,
    };
    let (actuated, mimic_warnings) = resolve_mimics(&movable, &mut joints, &context)?;
    warnings.extend(mimic_warnings);
    Ok(SerialChain {
        name: robot.name.clone(),
        base,
        tip,
        joints,
        links: chain_links,
        tip_offset: pending,
        tool: Frame::identity(),
        tip_and_tool: pending,
        actuated,
        planar: None,
        warnings,
    }
    .with_fast_paths())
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
    for (v, field) in [(l.lower, "limit lower"), (l.upper, "limit upper")] {
        if v.is_nan() {
            return Err(KinematicsError::NonFiniteValue {
                joint: j.name.clone(),
                field,
            });
        }
    }
    let velocity = (l.velocity.is_finite() && l.velocity > 0.0).then_some(l.velocity);
    if kind == JointKind::Continuous {
        return Ok(JointLimits {
            lower: None,
            upper: None,
            velocity,
        });
    }
    // urdf-rs fills an absent <limit> with zeros: lower == upper == 0 means
    // "no position limits given" (a joint locked at 0 is not a joint).
    if l.lower == 0.0 && l.upper == 0.0 {
        return Ok(JointLimits {
            lower: None,
            upper: None,
            velocity,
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
        });
    }
    Ok(JointLimits {
        lower: l.lower.is_finite().then_some(l.lower),
        upper: l.upper.is_finite().then_some(l.upper),
        velocity,
    })
}
