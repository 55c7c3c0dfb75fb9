//! `zd bench`: JSON keys and errors.

use std::process::Command;

mod common;
use common::robot;

#[test]
fn bench_reports_per_update_times() {
    let urdf = robot("panda.urdf");
    for args in [
        vec![
            "bench",
            "--urdf",
            urdf.as_str(),
            "--task",
            "pose",
            "--updates",
            "500",
            "--json",
        ],
        vec![
            "bench",
            "stewart",
            "--algorithm",
            "NI",
            "--updates",
            "500",
            "--json",
        ],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_zd"))
            .args(&args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        for key in [
            "algorithm",
            "task",
            "n",
            "updates",
            "median_ns",
            "p99_ns",
            "max_ns",
        ] {
            assert!(v.get(key).is_some(), "{key}");
        }
        assert_eq!(v["updates"], 500);
        let (median, p99, max) = (
            v["median_ns"].as_f64().unwrap(),
            v["p99_ns"].as_f64().unwrap(),
            v["max_ns"].as_f64().unwrap(),
        );
        assert!(median > 0.0 && median <= p99 && p99 <= max);
    }
    for (args, needle) in [
        (vec!["bench"], "--urdf is required"),
        (vec!["bench", "robot"], "unknown bench target"),
        (
            vec![
                "bench",
                "--urdf",
                urdf.as_str(),
                "--task",
                "pose",
                "--algorithm",
                "ZD-X",
            ],
            "--algorithm",
        ),
        (
            vec!["bench", "--urdf", urdf.as_str(), "--q0", "1,2"],
            "--q0",
        ),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_zd"))
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(
            err.contains(needle) && err.trim_end().lines().count() == 1,
            "{args:?}: {err}"
        );
    }
}
