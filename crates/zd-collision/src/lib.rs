#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

mod config;
mod error;
mod geometry;
mod mesh;
mod model;
mod query;
mod srdf;
mod urdf;

pub use config::{CollisionConfig, Obstacle, ObstacleSpec};
pub use error::{CollisionError, Result};
pub use geometry::{Geometry, MeshFiles, MAX_EXTENT};
pub use mesh::MESH_CAP;
pub use model::CollisionModel;
pub use query::{pair_distance, CollisionData, NearPair, EXTRA_POINTS};
pub use srdf::disabled_pairs;
pub use urdf::LinkCollision;
