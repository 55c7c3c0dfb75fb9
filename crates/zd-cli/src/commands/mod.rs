//! One module per `zd` subcommand.

/// `print!` to stdout that returns the write's error (a closed pipe, a
/// full disk) instead of panicking: `out!(...)?`-style, inside a function
/// returning `anyhow::Result`.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout().lock(), $($arg)*).map_err($crate::commands::stdout_error)?
    }};
}

/// `println!` to stdout that returns the write's error; see [`out!`].
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*).map_err($crate::commands::stdout_error)?
    }};
}

/// A failed write to stdout, kept as the `io::Error` it is (so that `main`
/// can end a closed pipe quietly) under a context that names stdout.
pub fn stdout_error(e: std::io::Error) -> anyhow::Error {
    anyhow::Error::new(e).context("writing to stdout")
}

pub mod bench;
pub mod formula;
pub mod kinematics;
mod outputs;
mod realtime;
pub mod servo;
pub mod stewart;
pub mod sweep;
mod sweep_parquet;
pub mod track;
mod track_plot;

/// `zd schema`: the JSON Schema of a scenario file, on stdout.
pub fn print_schema() -> anyhow::Result<()> {
    out!("{}", zd_scenario::scenario::json_schema());
    Ok(())
}
