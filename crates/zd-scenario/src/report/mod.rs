//! What the `zd` command reports, as data: the structures its `--json`
//! prints, built here so that the command and the Python package return
//! the same documents.

pub mod formula;
pub mod replay;
pub mod track;
