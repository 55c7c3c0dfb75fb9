//! The kinematic part of a URDF document, before urdf-rs reads it.
//!
//! ROS's parser (urdfdom) reads a robot as long as its kinematic tree is
//! well formed; what kinematics does not need (visuals, collisions,
//! materials, textures, meshes, `gazebo` and `transmission` blocks, unknown
//! elements) never makes a load fail there. This pass walks the XML once,
//! without recursion, and keeps only `<robot>`, its `<link name>`s and its
//! `<joint>`s with their `origin`, `parent`, `child`, `axis`, `limit` and
//! `mimic` (the first of each, as urdfdom takes the first). It also refuses
//! what no parser should take: nesting deeper than [`MAX_DEPTH`] and
//! unexpanded xacro. Every element it keeps has its line recorded, so later
//! errors can name it.

use std::collections::HashMap;
use std::fmt::Write;

use quick_xml::escape::escape;
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::error::{KinematicsError, Result};

/// The deepest element nesting accepted (tinyxml2, under urdfdom, stops at 500).
pub(super) const MAX_DEPTH: usize = 500;

/// Joint children that kinematics reads.
const JOINT_CHILDREN: [&str; 6] = ["origin", "parent", "child", "axis", "limit", "mimic"];

/// The kinematic document and where its elements were.
pub(super) struct Kinematic {
    /// `<robot>` with links and joints only, as XML for urdf-rs.
    pub xml: String,
    /// Line of each joint by name.
    pub joint_lines: HashMap<String, usize>,
    /// Line of each link by name.
    pub link_lines: HashMap<String, usize>,
    /// The attributes of each link's first `<inertial>`: its `origin`,
    /// `mass` and `inertia` elements' (read as numbers by `inertia.rs`).
    pub inertials: HashMap<String, RawInertial>,
}

/// A link's `<inertial>` as written, with its line.
#[derive(Clone, Debug, Default)]
pub(super) struct RawInertial {
    pub line: usize,
    pub origin: Vec<(String, String)>,
    pub mass: Vec<(String, String)>,
    pub inertia: Vec<(String, String)>,
}

/// What an open element is, for the elements inside it.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Place {
    Robot,
    Link,
    /// A link's first `<inertial>`.
    Inertial,
    Joint,
    /// Dropped (a visual, a `gazebo` block, a joint's `dynamics`), with
    /// everything inside it.
    Skipped,
}

/// Reads the kinematic part of `text`.
pub(super) fn kinematic_part(text: &str) -> Result<Kinematic> {
    let mut reader = Reader::from_str(text);
    let mut out = Kinematic {
        xml: String::new(),
        joint_lines: HashMap::new(),
        link_lines: HashMap::new(),
        inertials: HashMap::new(),
    };
    // The open elements, innermost last: a Vec, not recursion, so depth
    // costs memory (bounded by MAX_DEPTH) and never the stack.
    let mut open: Vec<Place> = Vec::new();
    let mut state = State::default();
    let mut lines = LineCounter::default();
    loop {
        let at = reader.buffer_position() as usize;
        let event = reader
            .read_event()
            .map_err(|e| xml_error(text, reader.error_position() as usize, &e.to_string()))?;
        match &event {
            Event::Start(e) | Event::Empty(e) => {
                let empty = matches!(event, Event::Empty(_));
                let line = lines.line(text, at);
                let place =
                    state.element(open.last().copied(), e, text, at, line, empty, &mut out)?;
                if !empty {
                    if open.len() >= MAX_DEPTH {
                        return Err(KinematicsError::Urdf {
                            message: format!(
                                "line {line}: elements nested deeper than {MAX_DEPTH}; a URDF robot needs 3 levels"
                            ),
                        });
                    }
                    open.push(place);
                }
            }
            Event::End(_) => match open.pop() {
                Some(Place::Robot) => out.xml.push_str("</robot>"),
                Some(Place::Joint) => out.xml.push_str("</joint>"),
                _ => {}
            },
            Event::Text(t) => check_xacro(text, at, &String::from_utf8_lossy(t))?,
            Event::Eof => break,
            _ => {}
        }
    }
    if !state.robot_seen {
        return Err(KinematicsError::Urdf {
            message: "no <robot> element".into(),
        });
    }
    Ok(out)
}

/// What the reader remembers between elements.
#[derive(Default)]
struct State {
    robot_seen: bool,
    /// The kinematic children the current joint has had (the first counts).
    joint_children: Vec<&'static str>,
    /// The link being read.
    link: String,
}

impl State {
    /// Writes what is kept of element `e` inside `parent`; returns what it is.
    #[allow(clippy::too_many_arguments)]
    fn element(
        &mut self,
        parent: Option<Place>,
        e: &BytesStart<'_>,
        text: &str,
        at: usize,
        line: usize,
        empty: bool,
        out: &mut Kinematic,
    ) -> Result<Place> {
        let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
        if name.starts_with("xacro:") {
            return Err(xacro(line));
        }
        let attrs = attributes(e, text, at)?;
        Ok(match (parent, name.as_str()) {
            (None, "robot") if !self.robot_seen => {
                self.robot_seen = true;
                write_element(&mut out.xml, &name, &attrs, empty);
                Place::Robot
            }
            (Some(Place::Robot), "link") => {
                let link = named(&attrs, "link", line)?;
                let _ = write!(out.xml, "<link name=\"{}\"/>", escape(link.as_str()));
                out.link_lines.entry(link.clone()).or_insert(line);
                self.link = link;
                Place::Link
            }
            (Some(Place::Link), "inertial") if !out.inertials.contains_key(&self.link) => {
                out.inertials.insert(
                    self.link.clone(),
                    RawInertial {
                        line,
                        ..RawInertial::default()
                    },
                );
                Place::Inertial
            }
            (Some(Place::Inertial), child @ ("origin" | "mass" | "inertia")) => {
                if let Some(raw) = out.inertials.get_mut(&self.link) {
                    let slot = match child {
                        "origin" => &mut raw.origin,
                        "mass" => &mut raw.mass,
                        _ => &mut raw.inertia,
                    };
                    if slot.is_empty() {
                        *slot = attrs;
                    }
                }
                Place::Skipped
            }
            (Some(Place::Robot), "joint") => {
                out.joint_lines
                    .entry(named(&attrs, "joint", line)?)
                    .or_insert(line);
                self.joint_children.clear();
                write_element(&mut out.xml, &name, &attrs, empty);
                Place::Joint
            }
            (Some(Place::Joint), child) => {
                if let Some(c) = JOINT_CHILDREN.iter().find(|c| **c == child) {
                    if !self.joint_children.contains(c) {
                        self.joint_children.push(c);
                        write_element(&mut out.xml, &name, &attrs, true);
                    }
                }
                Place::Skipped
            }
            _ => Place::Skipped,
        })
    }
}

fn write_element(xml: &mut String, name: &str, attrs: &[(String, String)], empty: bool) {
    let _ = write!(xml, "<{name}");
    for (k, v) in attrs {
        let _ = write!(xml, " {k}=\"{}\"", escape(v.as_str()));
    }
    xml.push_str(if empty { "/>" } else { ">" });
}

/// The `name` of a link or joint, which urdfdom requires.
fn named(attrs: &[(String, String)], element: &str, line: usize) -> Result<String> {
    match value(attrs, "name") {
        Some(n) if !n.is_empty() => Ok(n),
        _ => Err(KinematicsError::Urdf {
            message: format!("line {line}: <{element}> has no name"),
        }),
    }
}

fn value(attrs: &[(String, String)], key: &str) -> Option<String> {
    attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone())
}

/// The element's attributes, unescaped; xacro in any value is refused.
fn attributes(e: &BytesStart<'_>, text: &str, at: usize) -> Result<Vec<(String, String)>> {
    let mut out = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| xml_error(text, at, &err.to_string()))?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let v = a
            .unescape_value()
            .map_err(|err| xml_error(text, at, &err.to_string()))?
            .into_owned();
        check_xacro(text, at, &v)?;
        out.push((key, v));
    }
    Ok(out)
}

fn check_xacro(text: &str, at: usize, value: &str) -> Result<()> {
    if value.contains("${") || value.contains("$(") {
        return Err(xacro(line_of(text, at)));
    }
    Ok(())
}

fn xacro(line: usize) -> KinematicsError {
    KinematicsError::Urdf {
        message: format!(
            "line {line}: the file still contains xacro (${{...}} or xacro: elements); expand it first (xacro FILE.xacro > FILE.urdf)"
        ),
    }
}

fn xml_error(text: &str, at: usize, message: &str) -> KinematicsError {
    KinematicsError::Urdf {
        message: format!(
            "line {}: {}",
            line_of(text, at),
            message.split_whitespace().collect::<Vec<_>>().join(" ")
        ),
    }
}

/// Lines of increasing offsets, counted once: each call scans only the
/// text since the previous one (a line count from the start per element
/// would be quadratic in the file's size).
#[derive(Default)]
struct LineCounter {
    at: usize,
    newlines: usize,
}

impl LineCounter {
    /// The 1-based line of byte offset `at` (offsets must not decrease).
    fn line(&mut self, text: &str, at: usize) -> usize {
        let at = at.min(text.len()).max(self.at);
        self.newlines += text.as_bytes()[self.at..at]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        self.at = at;
        self.newlines + 1
    }
}

/// The 1-based line of byte offset `at` (for one error).
fn line_of(text: &str, at: usize) -> usize {
    let at = at.min(text.len());
    text.as_bytes()[..at]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}
