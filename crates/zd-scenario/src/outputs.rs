//! Outputs that never destroy an input: a file a command writes is
//! checked against the files it reads and its other outputs (by canonical
//! path) before anything runs. The command's and Python's outputs share it.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

use crate::scenario::shown;

/// A path made absolute and free of `.`/`..`/links where it exists (a file
/// not yet written: its folder's canonical path and its name).
fn canonical(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    match (path.parent(), path.file_name()) {
        (Some(dir), Some(name)) => {
            let dir = if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            };
            dir.canonicalize()
                .map_or_else(|_| path.to_path_buf(), |d| d.join(name))
        }
        _ => path.to_path_buf(),
    }
}

/// Refuses an output that is one of the `inputs` or another output.
///
/// # Errors
/// The first such output, named with its flag and the file it would overwrite.
pub fn check_distinct(inputs: &[PathBuf], outputs: &[(&str, &Path)]) -> Result<()> {
    let read: Vec<PathBuf> = inputs.iter().map(|p| canonical(p)).collect();
    for (i, (flag, out)) in outputs.iter().enumerate() {
        let c = canonical(out);
        if std::fs::metadata(&c).is_ok_and(|m| !m.is_file()) {
            continue; // a device such as /dev/stdout
        }
        if read.contains(&c) {
            bail!(
                "{flag}: {} is one of the files this run reads; write elsewhere",
                shown(out)
            );
        }
        if let Some((other, _)) = outputs[..i].iter().find(|(_, o)| canonical(o) == c) {
            bail!(
                "{flag}: {} is also the output of {other}; give each its own file",
                shown(out)
            );
        }
    }
    Ok(())
}
