//! `zd sweep`: a sweep file's grid, its shards, its summary, and bad input
//! refused before anything runs.

mod common;
use common::{repo, zd};

use serde_json::Value;

/// A folder of this test's own.
fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("zd-sweep-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes a sweep file (`@ROBOTS@` the shipped robots' folder, `@BASE@`
/// example 1) and returns its path.
fn sweep_file(d: &std::path::Path, body: &str) -> String {
    let robots = repo().join("crates/zd-kinematics/robots");
    let base = repo().join("scenarios/example1.toml");
    let text = body
        .replace("@ROBOTS@", &robots.display().to_string())
        .replace("@BASE@", &base.display().to_string());
    let path = d.join("sweep.toml");
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// The checked-in example sweep, made short.
const GAPS: &str = r#"
base = "@BASE@"
duration = 4.0
algorithms = ["NI", "ZD-III"]
[path]
period = 4.0
[grid]
tau = [0.01, 0.005, 0.0025]
"path.radius" = [0.3, 0.5]
"#;

/// The rows of a CSV without the per-step timings (which no two runs share).
fn rows_without_timing(csv: &str) -> Vec<Vec<String>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut reader = csv_reader(csv);
    let timing = ["actpu_ns", "median_ns", "p99_ns"];
    let keep: Vec<usize> = (0..header.len())
        .filter(|&k| !timing.contains(&header[k]))
        .collect();
    let mut rows = vec![keep.iter().map(|&k| header[k].to_string()).collect()];
    for record in reader.records() {
        let record = record.unwrap();
        rows.push(keep.iter().map(|&k| record[k].to_string()).collect());
    }
    rows
}

fn csv_reader(text: &str) -> csv::Reader<&[u8]> {
    csv::Reader::from_reader(text.as_bytes())
}

#[test]
fn shards_concatenate_into_the_whole_grid() {
    let d = dir("shards");
    let s = sweep_file(&d, GAPS);
    let out = |name: &str| d.join(name).display().to_string();
    // NI fails its tolerance at these gaps: exit 1, the rows still written.
    let whole = zd(&["sweep", &s, "--out", &out("whole.csv"), "--jobs", "2"]);
    assert_eq!(
        whole.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&whole.stderr)
    );
    let whole = std::fs::read_to_string(out("whole.csv")).unwrap();
    assert_eq!(whole.lines().count(), 1 + 6 * 2, "{whole}");
    let mut joined = Vec::new();
    for i in 1..=4 {
        let name = format!("part{i}.csv");
        let shard = format!("{i}/4");
        zd(&[
            "sweep",
            &s,
            "--shard",
            &shard,
            "--out",
            &out(&name),
            "--jobs",
            "1",
        ]);
        let part = rows_without_timing(&std::fs::read_to_string(out(&name)).unwrap());
        // Every shard has the whole's header.
        let skip = usize::from(!joined.is_empty());
        joined.extend(part.into_iter().skip(skip));
    }
    assert_eq!(joined, rows_without_timing(&whole));
    assert!(!d.join("whole.csv.partial").exists());
}

#[test]
fn the_summary_gives_each_algorithm_s_error_per_gap() {
    let d = dir("summary");
    let s = sweep_file(&d, GAPS);
    let out = zd(&["sweep", &s, "--json"]);
    let doc: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(doc["points"], 6);
    assert_eq!(doc["rows"].as_array().unwrap().len(), 12);
    let row = &doc["rows"][0];
    assert_eq!(row["point"], 0);
    assert_eq!(row["grid.tau"], 0.01);
    assert_eq!(row["grid.path.radius"], 0.3);
    assert_eq!(row["tau"], 0.01);
    let zd3 = &doc["summary"]["ZD-III"];
    assert_eq!(zd3["verdicts"]["tracked"], 6);
    let e: Vec<f64> = zd3["by_tau"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["median_msste"].as_f64().unwrap())
        .collect();
    // ZD-III's error is O(tau^4): halving tau divides it by about 16.
    let slope = (e[1] / e[0]).ln() / 2f64.ln();
    assert!((slope - 4.0).abs() < 0.2, "slope {slope}, errors {e:?}");
    let ni = &doc["summary"]["NI"];
    assert!(ni["verdicts"]["failed"].as_u64().unwrap() >= 1, "{ni}");
    let text = String::from_utf8_lossy(&zd(&["sweep", &s]).stdout).into_owned();
    assert!(
        text.contains("median msste") && text.contains("ZD-III"),
        "{text}"
    );
    // NI fails at the larger gaps: their rows say so, and no median of
    // failed runs is shown; ZD-III's slope is its order.
    let ni = text.lines().rfind(|l| l.starts_with("NI ")).unwrap();
    assert!(ni.contains("0/2") && ni.trim_end().ends_with('-'), "{ni}");
    let zd3 = text.lines().rfind(|l| l.starts_with("ZD-III ")).unwrap();
    let slope: f64 = zd3.split_whitespace().last().unwrap().parse().unwrap();
    assert!((slope - 4.0).abs() < 0.2, "{zd3}");
    let png = d.join("errors.png");
    zd(&["sweep", &s, "--plot", png.to_str().unwrap()]);
    let bytes = std::fs::read(&png).unwrap();
    assert!(
        bytes.starts_with(b"\x89PNG") && bytes.len() > 10_000,
        "{}",
        bytes.len()
    );
}

#[test]
fn robots_form_the_first_axis() {
    let d = dir("robots");
    let s = sweep_file(
        &d,
        r#"
tau = 0.005
duration = 2.0
algorithms = ["ZD-III"]
derivative = "known"
[path]
kind = "circle"
radius = 0.02
period = 2.0
[[robots]]
urdf = "@ROBOTS@/planar5.urdf"
task = "planar"
theta0 = [0.5, 0.5, 0.5, 0.5, 0.5]     # the middle of its (absent) limits is singular
[[robots]]
name = "panda"
urdf = "@ROBOTS@/panda.urdf"
base = "panda_link0"
tip = "panda_hand"
task = "position"
[grid]
h = [0.1, 0.2]
"#,
    );
    let out = zd(&["sweep", &s, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let names: Vec<(&str, f64)> = doc["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r["robot"].as_str().unwrap(), r["grid.h"].as_f64().unwrap()))
        .collect();
    assert_eq!(
        names,
        [
            ("planar5", 0.1),
            ("planar5", 0.2),
            ("panda", 0.1),
            ("panda", 0.2)
        ]
    );
    for row in doc["rows"].as_array().unwrap() {
        assert_eq!(row["verdict"], "tracked", "{row}");
        assert!(row["msste"].as_f64().unwrap() < 1e-6, "{row}");
    }
}

/// `zd sweep FILE` with `args` fails with exit 2, one line naming `what`,
/// and writes no rows.
fn refused(body: &str, args: &[&str], what: &[&str]) {
    let d = dir(&format!("bad-{}", what[0].len() + body.len()));
    let s = sweep_file(&d, body);
    let out_csv = d.join("rows.csv").display().to_string();
    let mut all = vec!["sweep", s.as_str(), "--out", out_csv.as_str()];
    all.extend_from_slice(args);
    let out = zd(&all);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    for w in what {
        assert!(err.contains(w), "{err:?} lacks {w:?}");
    }
    assert!(!d.join("rows.csv").exists() && !d.join("rows.csv.partial").exists());
}

#[test]
fn bad_sweeps_are_refused_before_anything_runs() {
    let missing = format!("{GAPS}\n[[robots]]\nurdf = \"@ROBOTS@/nowhere.urdf\"\n");
    refused(&missing, &[], &["robots", "entry 1", "nowhere.urdf"]);
    let huge = r#"
base = "@BASE@"
[grid]
tau = [0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1]
h = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
duration = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
"path.radius" = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
"path.period" = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
max_points = 10
"#;
    // max_points inside [grid] is a grid key, not the cap: refused by name.
    refused(huge, &[], &["max_points", "not a scenario key"]);
    let huge = huge
        .replace("max_points = 10\n", "")
        .replace("[grid]", "max_points = 1000\n[grid]");
    refused(&huge, &[], &["100000 points", "max_points = 1000"]);
    refused(GAPS, &["--shard", "3/2"], &["shard", "3/2"]);
    refused(GAPS, &["--shard", "0/2"], &["shard"]);
    let unknown = GAPS.replace("tau = [", "tua = [");
    refused(&unknown, &[], &["point 0", "tua"]);
    let empty = GAPS.replace("tau = [0.01, 0.005, 0.0025]", "tau = []");
    refused(&empty, &[], &["tau", "no values"]);
    let scalar = GAPS.replace("tau = [0.01, 0.005, 0.0025]", "tau = 0.01");
    refused(&scalar, &[], &["tau", "list of values"]);
    let bad_value = GAPS.replace("tau = [0.01, 0.005, 0.0025]", "tau = [0.01, -1.0]");
    refused(&bad_value, &[], &["point 1", "tau"]);
    refused(GAPS, &["--jobs", "0"], &["--jobs"]);
    refused(GAPS, &["--plot", "errors.pdf"], &["--plot", ".pdf"]);
    let unset = format!("{GAPS}\n[[robots]]\nurdf = \"${{ZD_NO_SUCH_FOLDER}}/a.urdf\"\n");
    refused(&unset, &[], &["ZD_NO_SUCH_FOLDER is not set"]);
    let twice = "\n[[robots]]\nurdf = \"@ROBOTS@/planar5.urdf\"\n";
    refused(
        &format!("{GAPS}{twice}{twice}"),
        &[],
        &["entries 1 and 2", "planar5"],
    );
}

#[test]
fn the_checked_in_sweeps_run_or_name_what_they_need() {
    let gaps = repo().join("scenarios/sweeps/example1-gaps.toml");
    let out = zd(&["sweep", gaps.to_str().unwrap(), "--json"]);
    let doc: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(doc["rows"].as_array().unwrap().len(), 6 * 4);
    assert_eq!(doc["summary"]["ZD-III"]["verdicts"]["tracked"], 6);
    // The collection's folders come from the environment, named when unset.
    let collection = repo().join("scenarios/sweeps/urdf-collection.toml");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_zd"))
        .args(["sweep", collection.to_str().unwrap()])
        .env_remove("ZD_EXAMPLE_ROBOT_DATA")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("ZD_EXAMPLE_ROBOT_DATA is not set"), "{err}");
}

#[test]
fn a_robot_s_urdf_is_read_from_the_sweep_file_s_folder() {
    // A decoy of the same name beside the base scenario: a sweep run by a
    // relative path must not take it.
    let d = dir("relative");
    std::fs::create_dir_all(d.join("sub")).unwrap();
    let robots = repo().join("crates/zd-kinematics/robots");
    std::fs::copy(robots.join("planar5.urdf"), d.join("arm.urdf")).unwrap();
    std::fs::copy(
        repo().join("tests/robots/arm7.urdf"),
        d.join("sub/arm.urdf"),
    )
    .unwrap();
    let base = std::fs::read_to_string(repo().join("scenarios/example1.toml"))
        .unwrap()
        .replace("../crates/zd-kinematics/robots/planar5.urdf", "arm.urdf")
        .replace("duration = 20.0", "duration = 1.0");
    std::fs::write(d.join("sub/base.toml"), base).unwrap();
    let sweep = "base = \"sub/base.toml\"\ntau = 0.01\n[[robots]]\nurdf = \"arm.urdf\"\n";
    std::fs::write(d.join("sweep.toml"), sweep).unwrap();
    let name = d.file_name().unwrap().to_str().unwrap().to_string();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_zd"))
        .args(["sweep", &format!("{name}/sweep.toml"), "--json"])
        .current_dir(d.parent().unwrap())
        .output()
        .unwrap();
    assert!(
        out.status.code().is_some_and(|c| c < 2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    for row in doc["rows"].as_array().unwrap() {
        // planar5's five joints, not the decoy's seven.
        assert_eq!(row["peak_velocity"].as_array().unwrap().len(), 5, "{row}");
    }
}

#[test]
fn outputs_never_overwrite_an_input_and_keys_are_read_as_written() {
    let d = dir("outputs");
    let s = sweep_file(&d, GAPS);
    let overwrite = zd(&["sweep", &s, "--out", &s]);
    let err = String::from_utf8_lossy(&overwrite.stderr);
    assert!(err.contains("one of the files this run reads"), "{err}");
    assert!(std::fs::read_to_string(&s).unwrap().contains("[grid]"));
    let gaps = std::fs::read_to_string(&s).unwrap();
    let svg = d.join("same.svg").display().to_string();
    let both = zd(&["sweep", &s, "--out", &svg, "--plot", &svg]);
    assert!(String::from_utf8_lossy(&both.stderr).contains("also the output of --out"));
    // An unquoted dotted key in [grid] is the table TOML makes of it.
    let bare = d.join("bare.toml");
    std::fs::write(&bare, gaps.replace("\"path.radius\"", "path.radius")).unwrap();
    let doc: Value =
        serde_json::from_slice(&zd(&["sweep", bare.to_str().unwrap(), "--json"]).stdout).unwrap();
    assert_eq!(doc["rows"][0]["grid.path.radius"], 0.3);
    // [grid] base is the scenario's key (the URDF's base link).
    let base = d.join("base.toml");
    std::fs::write(&base, format!("{gaps}base = [\"base\"]\n")).unwrap();
    let doc: Value =
        serde_json::from_slice(&zd(&["sweep", base.to_str().unwrap(), "--json"]).stdout).unwrap();
    assert_eq!(doc["rows"][0]["grid.base"], "base");
    // A base that is a sweep file is named as one.
    let twice = d.join("twice.toml");
    std::fs::write(&twice, format!("base = \"{}\"\n", bare.display())).unwrap();
    let err = String::from_utf8_lossy(&zd(&["sweep", twice.to_str().unwrap()]).stderr).into_owned();
    assert!(err.contains("is a sweep file, not a scenario"), "{err}");
    // A shard with no points says so and writes the header alone.
    let empty = d.join("empty.csv");
    let out = zd(&[
        "sweep",
        &s,
        "--shard",
        "1/10",
        "--out",
        empty.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stderr).contains("has no points"));
    assert_eq!(std::fs::read_to_string(&empty).unwrap().lines().count(), 1);
}

#[test]
fn a_folder_of_robots_is_every_chain_in_it() {
    let d = dir("folder");
    let robots = repo().join("crates/zd-kinematics/robots");
    let body = format!(
        "robots = {:?}\ntask = \"position\"\ntau = 0.005\nduration = 0.5\nalgorithms = [\"ZD-III\"]\n\
         [path]\nkind = \"circle\"\nradius = 0.01\nperiod = 1.0\n",
        robots.display().to_string()
    );
    let s = d.join("folder.toml");
    std::fs::write(&s, &body).unwrap();
    let doc: Value =
        serde_json::from_slice(&zd(&["sweep", s.to_str().unwrap(), "--json"]).stdout).unwrap();
    let names: Vec<&str> = doc["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["robot"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["panda:panda_hand_tcp", "planar5:tip"]);
    // A file zd cannot load is named, not skipped; an empty folder has no chain.
    let bad = d.join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::copy(robots.join("planar5.urdf"), bad.join("a.urdf")).unwrap();
    std::fs::write(
        bad.join("b.urdf"),
        "<robot name=\"x\"><link name=\"a\"/><joint",
    )
    .unwrap();
    std::fs::write(
        &s,
        body.replace(&robots.display().to_string(), &bad.display().to_string()),
    )
    .unwrap();
    let err = String::from_utf8_lossy(&zd(&["sweep", s.to_str().unwrap()]).stderr).into_owned();
    assert!(err.contains("b.urdf") && err.contains("robots"), "{err}");
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    std::fs::write(
        &s,
        body.replace(&robots.display().to_string(), &empty.display().to_string()),
    )
    .unwrap();
    let err = String::from_utf8_lossy(&zd(&["sweep", s.to_str().unwrap()]).stderr).into_owned();
    assert!(err.contains("no chain in"), "{err}");
}

#[test]
fn rows_as_parquet_hold_the_json_s_figures_typed() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let d = dir("parquet");
    let s = sweep_file(&d, GAPS);
    let out = d.join("rows.parquet");
    zd(&["sweep", &s, "--out", out.to_str().unwrap()]);
    let doc: Value = serde_json::from_slice(&zd(&["sweep", &s, "--json"]).stdout).unwrap();
    let json_rows = doc["rows"].as_array().unwrap();
    let reader = SerializedFileReader::new(std::fs::File::open(&out).unwrap()).unwrap();
    assert_eq!(
        reader.metadata().file_metadata().num_rows() as usize,
        json_rows.len()
    );
    let schema = reader.metadata().file_metadata().schema_descr_ptr();
    let kind = |name: &str| {
        let c = schema.columns().iter().find(|c| c.name() == name).unwrap();
        format!("{:?}", c.physical_type())
    };
    assert_eq!(
        (
            kind("msste").as_str(),
            kind("steps").as_str(),
            kind("algorithm").as_str()
        ),
        ("DOUBLE", "INT64", "BYTE_ARRAY")
    );
    use parquet::record::Field;
    for (row, json) in reader.get_row_iter(None).unwrap().zip(json_rows) {
        let row = row.unwrap();
        let value = |key: &str| match row
            .get_column_iter()
            .find(|(n, _)| n.as_str() == key)
            .unwrap()
            .1
        {
            Field::Null => Value::Null,
            Field::Long(v) => Value::from(*v),
            Field::Double(v) => Value::from(*v),
            Field::Bool(v) => Value::from(*v),
            Field::Str(v) => Value::from(v.as_str()),
            other => panic!("{key}: {other:?}"),
        };
        for key in [
            "point",
            "algorithm",
            "verdict",
            "msste",
            "steps",
            "grid.tau",
            "coefficients",
            "edge_of_range",
        ] {
            assert_eq!(value(key), json[key], "{key}");
        }
    }
}
