//! `zd`: the command-line front of the zd workspace.

mod commands;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Look-ahead zeroing-dynamics (ZD) tracking control for robot manipulators.
#[derive(Parser)]
#[command(name = "zd", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Discretization formulas: list the catalogue, analyse any formula.
    #[command(subcommand)]
    Formula(commands::formula::FormulaCommand),
    /// Describe a URDF chain, or evaluate its FK and Jacobian at --q.
    Kinematics(commands::kinematics::KinematicsArgs),
    /// Run look-ahead tracking from a scenario file (TOML).
    Track(commands::track::TrackArgs),
    /// Run every point of a sweep file's grid: one CSV row per run, a
    /// summary per algorithm (docs/sweeps.md).
    Sweep(commands::sweep::SweepArgs),
    /// Per-update cost of a tracker on your robot (`zd bench --urdf FILE` or `zd bench stewart`).
    Bench(commands::bench::BenchArgs),
    /// Stewart platform kinematics: ik (pose to legs), fk (legs to pose).
    #[command(subcommand)]
    Stewart(commands::stewart::StewartCommand),
    /// A second-order position servo's sampled model and the stability of
    /// the command that inverts it, per tau.
    Servo(commands::servo::ServoArgs),
    /// Print the JSON Schema of a scenario file (docs/scenario.md), for an
    /// editor to check scenario files as they are written.
    Schema,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("zd: {}", one_line_clap_error(&e.to_string()));
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Formula(cmd) => commands::formula::run(cmd),
        Command::Kinematics(args) => commands::kinematics::run(args),
        Command::Track(args) => commands::track::run(args),
        Command::Sweep(args) => commands::sweep::run(args),
        Command::Stewart(cmd) => commands::stewart::run(cmd),
        Command::Bench(args) => commands::bench::run(args),
        Command::Servo(args) => commands::servo::run(args),
        Command::Schema => commands::print_schema(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A run that did not track: the table said so.
        Err(e) if e.is::<commands::track::RunsFailed>() => ExitCode::from(1),
        // The reader went away (`zd … | head`): end quietly, as Unix tools do.
        Err(e) if closed_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            // One line: the chain of causes joined.
            let msg = format!("{e:#}").replace('\n', " ");
            eprintln!("zd: error: {msg}");
            ExitCode::from(2)
        }
    }
}

/// Whether `e` comes from writing into a pipe whose reader has closed it.
fn closed_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Folds clap's multi-line usage error into one line (up to its usage hint).
fn one_line_clap_error(rendered: &str) -> String {
    rendered
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}
