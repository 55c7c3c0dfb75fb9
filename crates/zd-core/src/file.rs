//! Reading the files the project is given (URDF, scenarios, waypoint CSVs,
//! Stewart geometries) with one size cap per kind of file: a file larger
//! than any real one of its kind, or a device without end (`/dev/zero`),
//! is refused after reading at most one byte past the cap, never read
//! until memory runs out.

use std::io::Read;
use std::path::Path;

/// One mebibyte.
const MIB: u64 = 1 << 20;

/// A kind of file and the most it may hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FileCap {
    /// The kind in the words of a message ("a URDF").
    pub what: &'static str,
    /// The largest size accepted (bytes).
    pub bytes: u64,
}

impl FileCap {
    /// A URDF: 64 MiB (the shipped Panda's is 18 kB; meshes are other files).
    pub const URDF: FileCap = FileCap {
        what: "a URDF",
        bytes: 64 * MIB,
    };
    /// A scenario (TOML): 16 MiB.
    pub const SCENARIO: FileCap = FileCap {
        what: "a scenario",
        bytes: 16 * MIB,
    };
    /// A waypoint CSV: 256 MiB, some five million rows `t,x,y,z`.
    pub const WAYPOINTS: FileCap = FileCap {
        what: "a waypoint CSV",
        bytes: 256 * MIB,
    };
    /// A Stewart geometry file (TOML): 16 MiB.
    pub const GEOMETRY: FileCap = FileCap {
        what: "a geometry file",
        bytes: 16 * MIB,
    };

    /// The cap in words: `64 MiB`, or bytes when not whole mebibytes.
    pub fn shown(&self) -> String {
        match self.bytes {
            b if b >= 1 << 30 && b % (1 << 30) == 0 => format!("{} GiB", b >> 30),
            b if b >= MIB && b % MIB == 0 => format!("{} MiB", b / MIB),
            b => format!("{b} bytes"),
        }
    }
}

/// A file that could not be read, or was too large to read.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FileError {
    /// The operating system could not read it, or it is not UTF-8 text.
    #[error("cannot read {}: {message}", path.escape_debug())]
    Io {
        /// The path given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// It holds more than its kind of file may.
    #[error("{} is larger than the {} {} may be", path.escape_debug(), cap.shown(), cap.what)]
    TooLarge {
        /// The path given.
        path: String,
        /// The cap it passed.
        cap: FileCap,
    },
}

/// The text of the file at `path`, of at most `cap.bytes` bytes: read
/// through `Read::take(cap + 1)`, so that a larger file or an endless
/// device stops one byte past the cap and is refused.
///
/// # Errors
/// [`FileError::TooLarge`] past the cap (naming it); [`FileError::Io`] for a
/// file that cannot be opened or read, or is not UTF-8.
pub fn read_text(path: &Path, cap: FileCap) -> Result<String, FileError> {
    let shown = || path.display().to_string();
    let io = |e: std::io::Error| FileError::Io {
        path: shown(),
        message: e.to_string(),
    };
    let too_large = || FileError::TooLarge { path: shown(), cap };
    let file = std::fs::File::open(path).map_err(io)?;
    let limit = cap.bytes.saturating_add(1);
    // A regular file says its size: refused without reading it, else read
    // into a buffer of that size. A device or a pipe gets the cap's buffer
    // at once (untouched pages cost nothing), never a doubling past it.
    let size = match file.metadata() {
        Ok(m) if m.is_file() && m.len() > cap.bytes => return Err(too_large()),
        Ok(m) if m.is_file() => m.len() + 1,
        _ => limit,
    };
    // At most a GiB up front: a cap beyond it grows the buffer as it reads.
    let mut bytes = Vec::with_capacity(usize::try_from(size.min(1 << 30)).unwrap_or(0));
    file.take(limit).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > cap.bytes {
        return Err(too_large());
    }
    String::from_utf8(bytes).map_err(|_| {
        io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "stream did not contain valid UTF-8",
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn caps_read_in_words() {
        assert_eq!(FileCap::URDF.shown(), "64 MiB");
        assert_eq!(FileCap::WAYPOINTS.shown(), "256 MiB");
        let gib = FileCap {
            what: "x",
            bytes: 1 << 30,
        };
        assert_eq!(gib.shown(), "1 GiB");
        let odd = FileCap {
            what: "x",
            bytes: 1000,
        };
        assert_eq!(odd.shown(), "1000 bytes");
    }

    #[test]
    fn a_file_at_the_cap_is_read_and_one_past_it_refused() {
        let dir = std::env::temp_dir().join(format!("zd-core-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("ten.txt");
        std::fs::write(&file, "0123456789").unwrap();
        let cap = |bytes| FileCap {
            what: "a test file",
            bytes,
        };
        assert_eq!(read_text(&file, cap(10)).unwrap(), "0123456789");
        let e = read_text(&file, cap(9)).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "{} is larger than the 9 bytes a test file may be",
                file.display()
            )
        );
        assert!(matches!(e, FileError::TooLarge { .. }));
        std::fs::write(&file, [0xff, 0xfe]).unwrap();
        let e = read_text(&file, cap(10)).unwrap_err().to_string();
        assert!(e.ends_with("stream did not contain valid UTF-8"), "{e}");
        let e = read_text(&dir.join("missing"), cap(10)).unwrap_err();
        assert!(matches!(e, FileError::Io { .. }), "{e}");
        assert!(e.to_string().starts_with("cannot read "), "{e}");
    }

    /// A regular file past the cap is refused by its size, unread (a sparse
    /// file of 64 MiB and one byte).
    #[test]
    fn a_file_past_the_cap_is_refused_by_its_size() {
        let dir = std::env::temp_dir().join(format!("zd-core-big-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("big.urdf");
        let f = std::fs::File::create(&file).unwrap();
        f.set_len(FileCap::URDF.bytes + 1).unwrap();
        let e = read_text(&file, FileCap::URDF).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("{} is larger than the 64 MiB a URDF may be", file.display())
        );
        f.set_len(FileCap::URDF.bytes).unwrap();
        assert_eq!(read_text(&file, FileCap::URDF).unwrap().len(), 64 << 20);
        std::fs::remove_file(&file).unwrap();
    }

    /// A device without end stops at the cap: /dev/zero reports no size.
    #[cfg(target_os = "linux")]
    #[test]
    fn an_endless_device_stops_at_the_cap() {
        let start = std::time::Instant::now();
        let e = read_text(Path::new("/dev/zero"), FileCap::URDF).unwrap_err();
        assert_eq!(
            e.to_string(),
            "/dev/zero is larger than the 64 MiB a URDF may be"
        );
        assert!(start.elapsed().as_secs_f64() < 20.0);
    }
}
