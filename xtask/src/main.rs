//! `cargo xtask <command>`: project automation (see `cargo xtask help`).

mod bench;
mod fuzz;
mod soak;
mod verify_order;

use std::process::ExitCode;

const HELP: &str = "\
cargo xtask <command>

commands:
  verify-order [--json FILE] [--quick]
      Measure the convergence orders (docs/tracking.md) and fail when a slope is off
      its theory by more than 0.15 or a run is not finite.
  bench [--quick] [--json FILE] [--plot FILE.svg] [--report-only]
      Run the criterion benchmarks (zd-bench), print their medians, and
      plot the scaling benchmarks (update time against joints);
      --report-only reads the last results without running.
  soak [--steps N]
      Example 1 with ZD-III at 1 ms for N updates (default 10^7): the error
      must stay at its MSSTE level, nothing may become NaN.
  fuzz <urdf|scenario|formula> [--time SECONDS]
      Run a cargo-fuzz target (needs `cargo install cargo-fuzz`; no
      sanitizer, so the stable toolchain serves) seeded with the shipped
      files, for SECONDS (default 60). CI runs the seeded property-test
      versions of the same targets instead.
  help
      This text.
";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("verify-order") => verify_order::main(&args[1..]),
        Some("bench") => bench::main(&args[1..]),
        Some("soak") => soak::main(&args[1..]),
        Some("fuzz") => fuzz::main(&args[1..]),
        Some("help") | Some("--help") | Some("-h") | None => {
            print!("{HELP}");
            return ExitCode::SUCCESS;
        }
        Some(other) => Err(anyhow::anyhow!(
            "unknown command {other:?}; try `cargo xtask help`"
        )),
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
