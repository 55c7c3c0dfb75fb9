//! One module per `zd` subcommand.

pub mod bench;
pub mod formula;
pub mod kinematics;
pub mod stewart;
pub mod track;
mod track_plot;
