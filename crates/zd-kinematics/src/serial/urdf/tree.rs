//! The URDF's kinematic tree: unique names, existing links, one parent per
//! link, no cycle; the base and tip links; the joints between them.

use std::collections::{HashMap, HashSet};

use super::ChainSpec;
use crate::error::{KinematicsError, Result};

/// A validated tree over a parsed robot.
pub(super) struct Tree<'a> {
    robot: &'a urdf_rs::Robot,
    links: HashMap<&'a str, usize>,
    /// Joint index by name.
    pub joints: HashMap<&'a str, usize>,
    /// The joint whose child a link is.
    parent_joint: HashMap<&'a str, usize>,
}

impl<'a> Tree<'a> {
    /// Checks names, links, parents and cycles.
    pub fn new(robot: &'a urdf_rs::Robot) -> Result<Self> {
        if robot.links.is_empty() {
            return Err(KinematicsError::Urdf {
                message: "the robot has no <link> elements".into(),
            });
        }
        let mut links = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if links.insert(l.name.as_str(), i).is_some() {
                return Err(KinematicsError::DuplicateLink {
                    name: l.name.clone(),
                });
            }
        }
        let mut tree = Self {
            robot,
            links,
            joints: HashMap::new(),
            parent_joint: HashMap::new(),
        };
        for (i, j) in robot.joints.iter().enumerate() {
            tree.add_joint(i, j)?;
        }
        tree.check_cycles()?;
        Ok(tree)
    }

    fn add_joint(&mut self, i: usize, j: &'a urdf_rs::Joint) -> Result<()> {
        if self.joints.insert(j.name.as_str(), i).is_some() {
            return Err(KinematicsError::DuplicateJoint {
                name: j.name.clone(),
            });
        }
        for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !self.links.contains_key(link.as_str()) {
                return Err(KinematicsError::MissingLink {
                    joint: j.name.clone(),
                    role,
                    link: link.clone(),
                });
            }
        }
        if let Some(&other) = self.parent_joint.get(j.child.link.as_str()) {
            return Err(KinematicsError::MultipleParents {
                link: j.child.link.clone(),
                first: self.robot.joints[other].name.clone(),
                second: j.name.clone(),
            });
        }
        self.parent_joint.insert(j.child.link.as_str(), i);
        Ok(())
    }

    /// Walking up from any link must end at a root within #links steps.
    fn check_cycles(&self) -> Result<()> {
        for l in &self.robot.links {
            let mut at = l.name.as_str();
            let mut steps = 0;
            while let Some(parent) = self.parent_of(at) {
                at = parent;
                steps += 1;
                if steps > self.robot.links.len() {
                    return Err(KinematicsError::Cycle {
                        link: l.name.clone(),
                    });
                }
            }
        }
        Ok(())
    }

    fn parent_of(&self, link: &str) -> Option<&'a str> {
        self.parent_joint
            .get(link)
            .map(|&j| self.robot.joints[j].parent.link.as_str())
    }

    fn known(&self, name: &str) -> Result<String> {
        if self.links.contains_key(name) {
            Ok(name.to_string())
        } else {
            Err(KinematicsError::UnknownLink { name: name.into() })
        }
    }

    /// The base: as named, or the one root link.
    pub fn base(&self, spec: &ChainSpec) -> Result<String> {
        if let Some(b) = &spec.base {
            return self.known(b);
        }
        let roots: Vec<String> = self
            .robot
            .links
            .iter()
            .filter(|l| !self.parent_joint.contains_key(l.name.as_str()))
            .map(|l| l.name.clone())
            .collect();
        match roots.as_slice() {
            [one] => Ok(one.clone()),
            _ => Err(KinematicsError::AmbiguousRoot { roots }),
        }
    }

    /// The tip: as named, or the one leaf below the base (the base itself
    /// when nothing hangs below it, a one-link object); it must be below
    /// the base.
    pub fn tip(&self, spec: &ChainSpec, base: &str) -> Result<String> {
        let tip = match &spec.tip {
            Some(t) => self.known(t)?,
            None => self.default_tip(base)?,
        };
        if !self.is_below(&tip, base) {
            return Err(KinematicsError::TipNotBelowBase {
                base: base.into(),
                tip,
            });
        }
        Ok(tip)
    }

    fn default_tip(&self, base: &str) -> Result<String> {
        let has_child: HashSet<&str> = self
            .robot
            .joints
            .iter()
            .map(|j| j.parent.link.as_str())
            .collect();
        let leaves: Vec<String> = self
            .robot
            .links
            .iter()
            .filter(|l| {
                !has_child.contains(l.name.as_str())
                    && l.name != base
                    && self.is_below(&l.name, base)
            })
            .map(|l| l.name.clone())
            .collect();
        match leaves.as_slice() {
            [] if !has_child.contains(base) => Ok(base.to_string()),
            [one] => Ok(one.clone()),
            _ => Err(KinematicsError::AmbiguousTip {
                base: base.into(),
                candidates: leaves,
            }),
        }
    }

    fn is_below(&self, link: &str, ancestor: &str) -> bool {
        let mut at = link;
        loop {
            if at == ancestor {
                return true;
            }
            match self.parent_of(at) {
                Some(parent) => at = parent,
                None => return false,
            }
        }
    }

    /// The joints from `base` to `tip`, in order (the tip is below the base).
    pub fn path(&self, base: &str, tip: &str) -> Vec<usize> {
        let mut path = Vec::new();
        let mut at = tip;
        while at != base {
            let j = self.parent_joint[at];
            path.push(j);
            at = self.robot.joints[j].parent.link.as_str();
        }
        path.reverse();
        path
    }
}
