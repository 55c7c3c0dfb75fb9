//! The `<disable_collisions link1 link2>` pairs of an SRDF (MoveIt's
//! semantic robot description), the self-collision pairs left out.

use std::path::Path;

use quick_xml::events::Event;
use quick_xml::Reader;

use crate::error::{CollisionError, Result};

/// The pairs an SRDF disables, as written.
///
/// # Errors
/// [`CollisionError::File`] when the file cannot be read;
/// [`CollisionError::Xml`] for text that is not XML or a
/// `<disable_collisions>` without both links.
pub fn disabled_pairs(path: &Path) -> Result<Vec<(String, String)>> {
    let text = zd_core::read_text(path, zd_core::FileCap::URDF).map_err(CollisionError::File)?;
    parse(&text).map_err(|message| CollisionError::Xml {
        file: path.display().to_string(),
        message,
    })
}

/// The disabled pairs of SRDF text.
pub(crate) fn parse(text: &str) -> std::result::Result<Vec<(String, String)>, String> {
    let mut reader = Reader::from_str(text);
    let mut pairs = Vec::new();
    loop {
        match reader.read_event().map_err(|e| e.to_string())? {
            Event::Start(e) | Event::Empty(e) if e.name().as_ref() == b"disable_collisions" => {
                let get = |key: &[u8]| {
                    e.attributes()
                        .flatten()
                        .find(|a| a.key.as_ref() == key)
                        .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
                };
                match (get(b"link1"), get(b"link2")) {
                    (Some(a), Some(b)) => pairs.push((a, b)),
                    _ => return Err("a <disable_collisions> lacks link1 or link2".into()),
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(pairs)
}
