//! Output files that never destroy an input: each is checked against the
//! files the command read and against the other outputs (by canonical
//! path) before anything runs, and written through a temporary file beside
//! it that is renamed over it at the end, so that a failed run leaves no
//! half file. A device (`/dev/stdout`) is written directly.

use std::fs::File;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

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

pub use zd_scenario::outputs::check_distinct;
