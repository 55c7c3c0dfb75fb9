//! Progress on stderr for the long tasks: the workspace's one bar and
//! spinner (`zd_scenario::progress`), and a child process's progress lines
//! through the spinner.

pub use zd_scenario::progress::{bar, spinner};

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
