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

#[test]
fn against_the_wall_clock_the_bench_reports_quantiles_and_overruns() {
    let urdf = robot("panda.urdf");
    let out = common::zd(&[
        "bench",
        "--urdf",
        &urdf,
        "--task",
        "pose",
        "--wall-clock",
        "0.2",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["updates"], 200);
    assert_eq!(v["scheduler"], "normal");
    for key in ["step", "start_jitter"] {
        let t = &v[key];
        let q = |k: &str| t[k].as_f64().unwrap();
        assert!(
            0.0 <= q("median_ns")
                && q("median_ns") <= q("p99_ns")
                && q("p99_ns") <= q("p999_ns")
                && q("p999_ns") <= q("max_ns"),
            "{key}: {t}"
        );
    }
    let overruns = v["overruns"].as_u64().unwrap();
    assert!(v["longest_overrun_streak"].as_u64().unwrap() <= overruns && overruns <= 200);
    // Text: the quantiles in microseconds, the overruns counted.
    let out = common::zd(&["bench", "stewart", "--wall-clock", "0.2"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("p99.9") && text.contains("overruns of the 1000 us period"),
        "{text}"
    );
    // Refused, naming the flag.
    for (args, says) in [
        (
            vec!["bench", "stewart", "--fifo", "10"],
            "only with --wall-clock",
        ),
        (
            vec!["bench", "stewart", "--wall-clock", "0"],
            "--wall-clock 0",
        ),
        (
            vec!["bench", "stewart", "--wall-clock", "1e9"],
            "--wall-clock",
        ),
        (
            vec!["bench", "stewart", "--wall-clock", "0.2", "--fifo", "200"],
            "--fifo 200",
        ),
    ] {
        let out = common::zd(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.code() == Some(2) && err.contains(says),
            "{args:?}: {err}"
        );
    }
}
