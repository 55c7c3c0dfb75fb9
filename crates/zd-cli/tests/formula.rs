//! `zd formula`: outputs, JSON keys, exit statuses.

mod common;
use common::{json, repo, zd};

#[test]
fn list_json_has_name_instants_order() {
    let v = json(&["formula", "list", "--json"]);
    let list = v.as_array().unwrap();
    assert_eq!(list.len(), 6);
    assert_eq!(list[5]["name"], "zd-o4-8");
    assert_eq!(list[5]["algorithm"], "ZD-IV");
    assert_eq!(list[5]["order"], 4);
    assert_eq!(list[2]["name"], "lzlm-2018");
    assert_eq!(list[2]["instants"], 5);
    assert_eq!(list[2]["order"], 3);
    assert_eq!(list[0]["order"], 1);
}

#[test]
fn analyze_by_name_and_by_coefficients_agree() {
    let a = json(&["formula", "analyze", "--name", "lzlm-2018", "--json"]);
    let b = json(&[
        "formula",
        "analyze",
        "--coeffs",
        "8/18,1/18,-6/18,-5/18,2/18",
        "--json",
    ]);
    for key in [
        "coefficients",
        "order",
        "error_constant",
        "zero_stable",
        "h_range",
        "roots",
    ] {
        assert_eq!(a[key], b[key], "{key}");
    }
    assert_eq!(a["error_constant"], "7/36");
    assert_eq!(a["coefficients"][0], "4/9");
    assert_eq!(a["zero_stable"], true);
    let hi = a["h_range"][1].as_f64().unwrap();
    assert!((hi - (17f64.sqrt() - 3.0) / 4.0).abs() < 1e-12);
    assert_eq!(a["roots"].as_array().unwrap().len(), 4);
    assert!((a["rho_best"].as_f64().unwrap() - 0.928).abs() < 1e-3);
    assert!((a["error_constant_f64"].as_f64().unwrap() - 7.0 / 36.0).abs() < 1e-15);
}

#[test]
fn decimals_and_unstable_formulas() {
    let v = json(&["formula", "analyze", "--coeffs", "1,-1.5,1,-0.5", "--json"]);
    assert_eq!(v["order"], 2);
    // A 0-unstable formula is analysed, not refused.
    let u = json(&["formula", "analyze", "--coeffs", "1/3,1/2,-1,1/6", "--json"]);
    assert_eq!(u["zero_stable"], false);
    assert_eq!(u["h_range"], serde_json::Value::Null);
}

#[test]
fn text_output_names_the_verdict() {
    let out = zd(&["formula", "analyze", "--name", "ZD-II"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("taylor-zhang") && text.contains("0-stable       yes"),
        "{text}"
    );
}

#[test]
fn bad_arguments_exit_2_with_one_line() {
    for args in [
        vec!["formula", "analyze", "--coeffs", "1,1"],
        vec!["formula", "analyze", "--coeffs", "1,abc"],
        vec!["formula", "analyze", "--coeffs", "0,1"],
        vec!["formula", "analyze", "--name", "nope"],
        vec!["formula", "analyze"],
        vec!["formula", "frobnicate"],
    ] {
        let out = zd(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("zd: error:"), "{err}");
    }
}

#[test]
fn design_reproduces_the_catalogue_entry_it_names() {
    let v = json(&[
        "formula",
        "design",
        "--instants",
        "5",
        "--order",
        "3",
        "--seed",
        "1",
        "--json",
    ]);
    for key in [
        "name",
        "instants",
        "coefficients",
        "order",
        "error_constant",
        "roots",
        "zero_stable",
        "h_range",
        "h_best",
        "rho_best",
        "objective_value",
        "provenance",
    ] {
        assert!(v.get(key).is_some(), "{key}");
    }
    let cat = json(&["formula", "analyze", "--name", "zd-wide5", "--json"]);
    assert_eq!(v["coefficients"], cat["coefficients"]);
    assert_eq!(v["provenance"]["seed"], 1);
    assert_eq!(v["provenance"]["instants"], 5);
    assert_eq!(v["provenance"]["objective"], "gain-range");
    assert!((v["objective_value"].as_f64().unwrap() - 1.0 / 3.0).abs() < 1e-9);
    // Impossible requests: a clear message, exit 2, no formula.
    for args in [
        vec!["formula", "design", "--instants", "4", "--order", "4"],
        vec!["formula", "design", "--instants", "4", "--order", "3"],
        vec![
            "formula",
            "design",
            "--instants",
            "5",
            "--order",
            "3",
            "--objective",
            "speed",
        ],
    ] {
        let out = zd(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
}

#[test]
fn design_minimizes_the_noise_gain_at_a_gain() {
    let args = |history: &'static str| {
        [
            "formula",
            "design",
            "--instants",
            "6",
            "--order",
            "3",
            "--minimize",
            "noise-gain",
            "--h",
            "0.1",
            "--history",
            history,
            "--json",
        ]
    };
    let v = json(&args("measured"));
    assert_eq!(v["provenance"]["objective"], "noise-gain");
    assert!(v["order"].as_u64().unwrap() >= 3);
    let coeffs: Vec<String> = v["coefficients"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap().to_owned())
        .collect();
    // The reported objective is the designed formula's own noise gain, as
    // `zd formula analyze` reports it, and below ZD-III's at the same h.
    let own = json(&[
        "formula",
        "analyze",
        "--coeffs",
        &coeffs.join(","),
        "--h",
        "0.1",
        "--json",
    ]);
    assert_eq!(v["objective_value"], own["noise_gain"]);
    let zd3 = json(&[
        "formula", "analyze", "--name", "ZD-III", "--h", "0.1", "--json",
    ]);
    assert!(v["objective_value"].as_f64().unwrap() < zd3["noise_gain"].as_f64().unwrap());
    let c = json(&args("commanded"));
    assert!(c["objective_value"].as_f64().unwrap() < zd3["noise_gain_commanded"].as_f64().unwrap());
    // The designed formula runs in a scenario by its coefficients, with
    // the order it was designed to keep.
    let scenario = format!(
        "urdf = \"{}/crates/zd-kinematics/robots/panda.urdf\"\ntask = \"position\"\n\
         theta0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]\ntau = [0.002, 0.001]\n\
         duration = 8.0\nalgorithms = [\"{}\"]\n[path]\nkind = \"circle\"\nradius = 0.05\nperiod = 4.0\n",
        repo().display(),
        coeffs.join(",")
    );
    let file = std::env::temp_dir().join(format!("zd-designed-{}.toml", std::process::id()));
    std::fs::write(&file, scenario).unwrap();
    let run = json(&["track", file.to_str().unwrap(), "--json"]);
    std::fs::remove_file(&file).unwrap();
    let e: Vec<f64> = (0..2)
        .map(|i| run["runs"][i]["msste"].as_f64().unwrap())
        .collect();
    let slope = (e[0] / e[1]).log2();
    assert!(slope > 3.5 && e[1] < 1e-11, "{e:?}");
    // A maximised objective is not minimised.
    let out = zd(&[
        "formula",
        "design",
        "--instants",
        "5",
        "--order",
        "3",
        "--minimize",
        "radius",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("--minimize"), "{err}");
}

#[test]
fn family_scan_finds_the_zero_stable_interval() {
    let out = zd(&[
        "formula",
        "family",
        "--instants",
        "5",
        "--order",
        "3",
        "--from",
        "0",
        "--to",
        "0.25",
        "--points",
        "1001",
        "--mark",
        "lzlm-2018,zd-wide5",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    // The exact interval is (1/12, 1/6); the scan step is 0.00025.
    assert!(text.contains("[0.0835, 0.1665]"), "{text}");
    assert!(
        text.contains("lzlm-2018: a_4 = 0.111111, h_max = 0.280776"),
        "{text}"
    );
    let out = zd(&["formula", "family", "--instants", "7", "--order", "4"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn analyze_at_a_gain_reports_the_noise_gains() {
    let v = json(&[
        "formula", "analyze", "--name", "ZD-III", "--h", "0.1", "--json",
    ]);
    let zd3 = zd_core::catalogue("ZD-III").unwrap();
    for (key, history) in [
        ("noise_gain", zd_core::HistorySource::Measured),
        ("noise_gain_commanded", zd_core::HistorySource::Commanded),
    ] {
        let exact = zd3.noise_gain(0.1, history).unwrap();
        assert_eq!(v[key].as_f64().unwrap(), exact, "{key}");
    }
    assert!((v["noise_gain"].as_f64().unwrap() - 1.6235).abs() < 1e-4);
    assert!((v["spectral_radius"].as_f64().unwrap() - 0.9374).abs() < 1e-4);
    // Without --h the keys are absent; an unstable h is refused by name.
    let plain = json(&["formula", "analyze", "--name", "ZD-III", "--json"]);
    assert!(plain.get("noise_gain").is_none());
    let out = zd(&["formula", "analyze", "--name", "ZD-III", "--h", "0.5"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("--h: gain h = 0.5 is outside the stable range"),
        "{err}"
    );
}
