//! The Stewart platform (docs/tracking.md): six legs of controllable length join base
//! anchors to platform anchors. Inverse kinematics is closed form; forward
//! kinematics is Newton's method on `IK(x) = l`, warm-started, with a
//! tolerance, an iteration cap and a typed failure.
//!
//! ```
//! use zd_kinematics::stewart::{PlatformPose, StewartData, StewartGeometry};
//! let g = StewartGeometry::default();
//! let mut data = StewartData::default();
//! let home = PlatformPose::home();
//! g.inverse_kinematics(&home, &mut data).unwrap();
//! let legs = *data.legs();
//! // Forward kinematics from a guess 5 cm off recovers the pose.
//! let mut guess = home;
//! guess.position.x += 0.05;
//! let (pose, report) = g.forward_kinematics(&legs, &guess, &mut data).unwrap();
//! assert!((pose.position - home.position).norm() < 1e-12);
//! assert!(report.iterations <= 8);
//! ```

mod fk;
mod geometry;
mod ik;
mod spec;

pub use fk::{FkOptions, FkReport};
pub use geometry::{LegLimits, PlatformPose, StewartData, StewartGeometry};
pub use spec::GeometrySpec;
