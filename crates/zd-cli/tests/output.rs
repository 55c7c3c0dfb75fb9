//! Writes to stdout that fail: a full disk gets one line on stderr and exit
//! 2, a reader that closes the pipe (`zd … | head`) ends the command
//! quietly; never a panic.

mod common;
use common::repo;

use std::io::Read;
use std::process::{Command, Stdio};

fn zd() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_zd"));
    c.current_dir(repo());
    c
}

#[test]
fn a_full_disk_is_one_line_and_exit_2_in_every_subcommand() {
    if !std::path::Path::new("/dev/full").exists() {
        return;
    }
    for args in [
        &["formula", "list"][..],
        &[
            "kinematics",
            "--urdf",
            "crates/zd-kinematics/robots/panda.urdf",
            "--json",
        ],
        &["stewart", "ik", "--pose", "0.05,0,1.05,0,0,0.1"],
        &["track", "scenarios/example1.toml"],
        &["track", "scenarios/example1.toml", "--json"],
    ] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = zd().args(args).stdout(full).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.contains("writing to stdout") && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn a_closed_pipe_ends_quietly() {
    for args in [
        &["track", "scenarios/panda-pose-circle.toml", "--json"][..],
        &["track", "scenarios/example1.toml", "--csv", "/dev/stdout"],
        &["formula", "list"],
    ] {
        let mut child = zd()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut first = [0u8; 10];
        child.stdout.take().unwrap().read_exact(&mut first).unwrap();
        // The reader goes away after 10 bytes, as `head -c 10` does.
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success() || out.status.code() == Some(1),
            "{args:?}: {:?} {err}",
            out.status
        );
        assert!(
            !err.contains("panicked") && !err.contains("Broken pipe"),
            "{args:?}: {err}"
        );
    }
}
