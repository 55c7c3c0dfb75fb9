//! The one error type of zd-collision.

use std::path::PathBuf;

/// Everything that can go wrong building a collision model or querying it.
///
/// Each variant names what is wrong and where (the link, the file, the
/// key); no function of this crate panics on user input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CollisionError {
    /// A bad input in the workspace's shared words (a wrong length, a value
    /// that is not finite, a parameter out of its domain).
    #[error(transparent)]
    Input(#[from] zd_core::InputError),
    /// The chain's kinematics failed.
    #[error(transparent)]
    Kinematics(#[from] zd_kinematics::KinematicsError),
    /// A file (URDF, SRDF, mesh) could not be read.
    #[error(transparent)]
    File(zd_core::FileError),
    /// The URDF or SRDF text is not valid XML, or an element lacks what it needs.
    #[error("{file}: {message}")]
    Xml {
        /// Which document (`URDF`, `SRDF`, or its path).
        file: String,
        /// What is wrong, with the line.
        message: String,
    },
    /// A collision shape that is not one (a non-finite or non-positive
    /// size, a mesh with no volume), naming its owner.
    #[error("{owner}: {reason}")]
    Shape {
        /// The link (`link "panda_link3"`) or obstacle (`obstacles[2]`).
        owner: String,
        /// What is wrong.
        reason: String,
    },
    /// A mesh file that cannot be found or read, naming the link and the file.
    #[error("{owner}: mesh {filename:?}: {reason}")]
    Mesh {
        /// The link or obstacle whose geometry names the mesh.
        owner: String,
        /// The file name as written.
        filename: String,
        /// Why it cannot be used (not found on the package path, unreadable,
        /// an unsupported format).
        reason: String,
    },
    /// An SRDF that names a link the robot does not have.
    #[error(
        "SRDF {path:?}: <disable_collisions> names link {link:?}, which the URDF does not have"
    )]
    UnknownLink {
        /// The SRDF's path.
        path: PathBuf,
        /// The link it names.
        link: String,
    },
}

/// Results of this crate.
pub type Result<T> = std::result::Result<T, CollisionError>;

pub(crate) fn bad(what: &'static str, value: f64, reason: &'static str) -> CollisionError {
    CollisionError::Input(zd_core::InputError::InvalidParameter {
        what,
        value,
        reason,
    })
}
