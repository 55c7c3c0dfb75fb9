//! One module per `zd` subcommand.

pub mod formula;
pub mod kinematics;
pub mod track;
