//! Output files that never destroy an input: each is checked against the
//! files the command read and against the other outputs (by canonical
//! path) before anything runs, and written through a temporary file beside
//! it that is renamed over it at the end, so that a failed run leaves no
//! half file. A device (`/dev/stdout`) is written directly.

use std::fs::File;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

use zd_scenario::scenario::shown;

/// An output being written.
pub struct Staged {
    target: PathBuf,
    /// The temporary file, for a regular file (`None`: written directly).
    temp: Option<PathBuf>,
}

impl Staged {
    /// Opens the output `target` of option `flag` for writing.
    ///
    /// # Errors
    /// A folder that is missing or read-only, named with the flag.
    pub fn create(flag: &str, target: &Path) -> Result<(Self, File)> {
        let direct = std::fs::metadata(target).is_ok_and(|m| !m.is_file());
        let temp = (!direct).then(|| temporary(target));
        let at = temp.as_deref().unwrap_or(target);
        let file =
            File::create(at).with_context(|| format!("{flag}: cannot create {}", shown(target)))?;
        Ok((
            Self {
                target: target.to_path_buf(),
                temp,
            },
            file,
        ))
    }

    /// Where the output is being written.
    pub fn path(&self) -> &Path {
        self.temp.as_deref().unwrap_or(&self.target)
    }

    /// The output is complete: it takes the target's place.
    ///
    /// # Errors
    /// The rename's.
    pub fn commit(mut self) -> Result<()> {
        if let Some(temp) = self.temp.take() {
            std::fs::rename(&temp, &self.target)
                .with_context(|| format!("cannot write {}", shown(&self.target)))?;
        }
        Ok(())
    }
}

impl Staged {
    /// The output is not complete but what it holds is kept, at the
    /// returned path (the temporary file, or the target when written
    /// directly).
    pub fn keep(mut self) -> PathBuf {
        self.temp.take().unwrap_or_else(|| self.target.clone())
    }
}

impl Drop for Staged {
    /// An output never committed leaves nothing behind.
    fn drop(&mut self) {
        if let Some(temp) = &self.temp {
            let _ = std::fs::remove_file(temp);
        }
    }
}

/// `target`'s temporary sibling, with the same extension (which picks a
/// plot's format).
fn temporary(target: &Path) -> PathBuf {
    let stem = target
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let ext = target
        .extension()
        .map_or_else(String::new, |e| format!(".{}", e.to_string_lossy()));
    target.with_file_name(format!(".{stem}.zd-part-{}{ext}", std::process::id()))
}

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
