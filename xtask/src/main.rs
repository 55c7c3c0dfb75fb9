//! `cargo xtask <command>`: project automation (see `cargo xtask help`).

mod bench;
mod crate_graph;
mod figure;
mod fuzz;
mod package;
mod progress;
mod soak;
mod verify_order;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Project automation for zd.
#[derive(Parser)]
#[command(name = "cargo xtask", bin_name = "cargo xtask")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Measure the convergence orders (docs/tracking.md) and fail when a
    /// slope is off its theory by more than 0.15 or a run is not finite.
    VerifyOrder(verify_order::Options),
    /// Run the criterion benchmarks (zd-bench), print their medians, and
    /// plot the scaling benchmarks (update time against joints).
    Bench(bench::Options),
    /// Example 1 with ZD-III at 1 ms for N updates: the error must stay at
    /// its MSSTE level, nothing may become NaN.
    Soak(soak::Options),
    /// Run a cargo-fuzz target (needs `cargo install cargo-fuzz`; no
    /// sanitizer, so the stable toolchain serves) seeded with the shipped
    /// files. CI runs the seeded property-test versions of the same targets.
    Fuzz(fuzz::Options),
    /// Draw the crates and their dependencies from `cargo metadata` into
    /// docs/img/crates.svg (`--check`: fail if the picture is stale).
    CrateGraph(crate_graph::Options),
    /// Package the library crates in dependency order and build and run
    /// each unpacked package's tests against the others (no upload).
    Package(package::Options),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // --help prints and succeeds; a bad flag is exit 2.
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result = match cli.command {
        Command::VerifyOrder(o) => verify_order::main(&o),
        Command::Bench(o) => bench::main(&o),
        Command::Soak(o) => soak::main(&o),
        Command::Fuzz(o) => fuzz::main(&o),
        Command::Package(o) => package::main(&o),
        Command::CrateGraph(o) => crate_graph::main(&o),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("xtask: error: {e:#}");
            ExitCode::from(2)
        }
    }
}
