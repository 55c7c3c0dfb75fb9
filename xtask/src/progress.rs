//! Progress bars on stderr (indicatif) for the long tasks: drawn only when
//! stderr is a terminal, so logs and pipes get nothing.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

fn target() -> ProgressDrawTarget {
    if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    }
}

/// A bar of `len` units named `what`; hidden unless stderr is a terminal.
pub fn bar(len: u64, what: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(len), target());
    let style = ProgressStyle::with_template(
        "{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed}, about {eta} left)",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .progress_chars("=> ");
    bar.set_style(style);
    bar.set_prefix(what.to_string());
    bar
}

/// A spinner with the elapsed time and the latest `msg`, for a task of
/// unknown length; hidden unless stderr is a terminal.
pub fn spinner(what: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(None, target());
    bar.set_style(
        ProgressStyle::with_template("{prefix} {spinner} {elapsed} {wide_msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    bar.set_prefix(what.to_string());
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

/// Which output of a child process carries its progress lines.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// Its standard output (criterion).
    Stdout,
    /// Its standard error (libFuzzer).
    Stderr,
}

/// Runs `cmd`. On a terminal, its `stream` goes through a spinner: lines
/// that `is_status` says are progress become the spinner's message, the
/// others are printed above it. Elsewhere the child's output is left alone.
///
/// # Errors
/// When the child cannot be started or waited for.
pub fn run_child(
    cmd: &mut std::process::Command,
    what: &str,
    stream: Stream,
    is_status: fn(&str) -> bool,
) -> std::io::Result<std::process::ExitStatus> {
    use std::io::BufRead;
    if !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        return cmd.status();
    }
    match stream {
        Stream::Stdout => cmd.stdout(std::process::Stdio::piped()),
        Stream::Stderr => cmd.stderr(std::process::Stdio::piped()),
    };
    let mut child = cmd.spawn()?;
    let out: Box<dyn std::io::Read> = match stream {
        Stream::Stdout => Box::new(child.stdout.take().ok_or(std::io::ErrorKind::BrokenPipe)?),
        Stream::Stderr => Box::new(child.stderr.take().ok_or(std::io::ErrorKind::BrokenPipe)?),
    };
    let bar = spinner(what);
    for line in std::io::BufReader::new(out).lines() {
        let line = line?;
        if is_status(&line) {
            bar.set_message(line);
        } else {
            bar.println(line);
        }
    }
    bar.finish_and_clear();
    child.wait()
}
