//! The rules the architecture depends on (docs/architecture.md), kept by
//! tests so that they cannot slip as features come on top:
//! - short functions: none in `crates/*/src` or `xtask/src` over 80 lines;
//! - layered crates: each depends only on crates below it, and nothing on
//!   the command (`zd-cli`), the Python package or the automation;
//! - words from the code's world: no comment or doc dates itself by the
//!   history of the work or cites a file outside the repository;
//! - `docs/architecture.md` names only files that exist;
//! - no two types of the libraries share a name.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The longest function allowed, in lines from its signature to its
/// closing brace.
const MAX_FUNCTION_LINES: usize = 80;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every file under `dir` (recursively) whose name ends in one of `exts`,
/// skipping build output and hidden folders.
fn files(dir: &Path, exts: &[&str]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for entry in entries {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            if path.is_dir() {
                if name != "target" && name != "node_modules" && !name.starts_with('.') {
                    stack.push(path);
                }
            } else if exts.iter().any(|e| name.ends_with(e)) {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

fn shown(path: &Path) -> String {
    path.strip_prefix(root())
        .unwrap_or(path)
        .display()
        .to_string()
}

/// The name of the function a line opens, if it opens one: `fn`, after
/// any of `pub`, `pub(…)`, `const`, `async`, `unsafe`.
fn function_name(line: &str) -> Option<&str> {
    let mut rest = line.trim_start();
    loop {
        if let Some(r) = rest.strip_prefix("pub(") {
            rest = r.split_once(')')?.1.trim_start();
        } else if let Some(r) = ["pub ", "const ", "async ", "unsafe "]
            .iter()
            .find_map(|p| rest.strip_prefix(p))
        {
            rest = r.trim_start();
        } else {
            break;
        }
    }
    let name = rest.strip_prefix("fn ")?;
    let end = name.find(|c: char| !(c.is_alphanumeric() || c == '_'))?;
    Some(&name[..end])
}

/// Each function of a rustfmt-formatted file with its length in lines: from
/// its signature to the closing brace at the signature's indentation.
/// Declarations without a body are skipped.
fn function_lengths(text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some(name) = function_name(line) else {
            continue;
        };
        let indent = line.len() - line.trim_start().len();
        let close = format!("{}}}", &line[..indent]);
        let mut end = None;
        for (j, l) in lines.iter().enumerate().skip(i) {
            let t = l.trim_end();
            if j == i && t.ends_with('}') && t.contains('{') {
                end = Some(j);
                break;
            }
            if t == close {
                end = Some(j);
                break;
            }
            if t.ends_with(';') && !lines[i..j].iter().any(|s| s.trim_end().ends_with('{')) {
                break; // a declaration: no body
            }
        }
        if let Some(end) = end {
            out.push((name.to_string(), i + 1, end - i + 1));
        }
    }
    out
}

#[test]
fn the_function_scanner_measures_what_rustfmt_writes() {
    let text = "fn a() {\n    x();\n}\n\npub(crate) const fn b(\n    y: u8,\n) -> u8 {\n    y\n}\n\
                trait T {\n    fn c(&self);\n    fn d(&self) -> u8 { 1 }\n}\n";
    let got = function_lengths(text);
    assert_eq!(
        got,
        vec![
            ("a".to_string(), 1, 3),
            ("b".to_string(), 5, 5),
            ("d".to_string(), 12, 1),
        ]
    );
}

#[test]
fn no_function_is_longer_than_80_lines() {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path().join("src"))
        .collect();
    dirs.push(root().join("xtask/src"));
    let mut long = Vec::new();
    for dir in dirs {
        for file in files(&dir, &[".rs"]) {
            let text = std::fs::read_to_string(&file).unwrap();
            for (name, line, len) in function_lengths(&text) {
                if len > MAX_FUNCTION_LINES {
                    long.push(format!("{}:{line} {name} ({len} lines)", shown(&file)));
                }
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines: {long:#?}"
    );
}

/// Each package's layer: a package may depend (normal, dev or build) only
/// on zd packages of a lower layer. A package missing here fails the test,
/// so that a new crate is placed on purpose.
const LAYERS: &[(&str, u8)] = &[
    ("zd-testkit", 0),
    ("zd-plot", 0),
    ("zd-replay", 0),
    ("zd-core", 1),
    ("zd-kinematics", 2),
    ("zd-collision", 3),
    ("zd-control", 4),
    ("zd-scenario", 5),
    ("zd-bench", 6),
    ("zd-cli", 7),
    ("zd-py", 7),
    ("xtask", 7),
    ("zd-fuzz", 7),
    ("zd-workspace-tests", 7),
];

/// The zd packages of a manifest's metadata, each with its zd
/// dependencies (declared, all kinds).
fn zd_dependencies(manifest: &Path) -> Vec<(String, Vec<String>)> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .arg("--manifest-path")
        .arg(manifest)
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let is_ours = |n: &str| n.starts_with("zd-") || n == "xtask";
    meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let deps = p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                .map(|d| d["name"].as_str().unwrap().to_string())
                .filter(|n| is_ours(n))
                .collect();
            (p["name"].as_str().unwrap().to_string(), deps)
        })
        .collect()
}

#[test]
fn the_crates_depend_in_layers() {
    let layer = |name: &str| LAYERS.iter().find(|(n, _)| *n == name).map(|(_, l)| *l);
    let mut packages = zd_dependencies(&root().join("Cargo.toml"));
    packages.extend(zd_dependencies(&root().join("fuzz/Cargo.toml")));
    assert!(packages.len() >= 10, "{packages:?}");
    let mut bad = Vec::new();
    for (name, deps) in &packages {
        let Some(own) = layer(name) else {
            bad.push(format!("{name} has no layer in LAYERS"));
            continue;
        };
        for dep in deps {
            match layer(dep) {
                Some(l) if l < own => {}
                _ => bad.push(format!("{name} (layer {own}) depends on {dep}")),
            }
        }
    }
    assert!(bad.is_empty(), "{bad:#?}");
    // What the rule is for: the libraries, the Python package and the
    // automation never link the command.
    for (name, deps) in &packages {
        assert!(
            !deps.iter().any(|d| d == "zd-cli"),
            "{name} depends on zd-cli"
        );
    }
}

/// Words that date a comment or a doc by the history of the work (an
/// issue, a session, a round of work), or cite a file the repository's
/// reader does not have. A number is dated by a date and a commit instead.
fn history_words(line: &str) -> Option<&'static str> {
    let lower = line.to_lowercase();
    let phrases: &[(&str, &str)] = &[
        ("round of work", "a round of work"),
        ("rounds of work", "a round of work"),
        ("first round", "a round of work"),
        ("second round", "a round of work"),
        ("third round", "a round of work"),
        ("earlier stop", "a stop of work"),
        ("last stop", "a stop of work"),
        ("this stop", "a stop of work"),
        ("the review after", "a review of the work"),
        ("review mends", "a review of the work"),
        ("../shared", "a file outside the repository"),
        ("/work/", "a file outside the repository"),
    ];
    if let Some((_, what)) = phrases.iter().find(|(w, _)| lower.contains(w)) {
        return Some(what);
    }
    if was_a_size(&lower) {
        return Some("a size the work once had (was N MB)");
    }
    let words: &[(&str, &str)] = &[
        ("issue", "an issue of the work"),
        ("issues", "an issue of the work"),
        ("session", "a session of work"),
        ("sessions", "a session of work"),
    ];
    lower
        .split(|c: char| !c.is_alphanumeric())
        .find_map(|w| words.iter().find(|(k, _)| *k == w).map(|(_, what)| *what))
}

/// Whether `lower` says what a size was: "was 28 MB", "was 3.1 kb".
fn was_a_size(lower: &str) -> bool {
    lower.match_indices("was ").any(|(i, w)| {
        let rest = &lower[i + w.len()..];
        let digits = rest
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(rest.len());
        digits > 0
            && ["mb", "kb", "gb", " mb", " kb", " gb"]
                .iter()
                .any(|u| rest[digits..].starts_with(u))
    })
}

#[test]
fn nothing_dates_itself_by_the_history_of_the_work() {
    let mut bad = Vec::new();
    for file in files(&root(), &[".rs", ".md", ".toml", ".py", ".sh", ".pyi"]) {
        if file.ends_with("tests/architecture.rs") {
            continue; // the rule's own word list
        }
        let Ok(text) = std::fs::read_to_string(&file) else {
            continue;
        };
        for (i, line) in text.lines().enumerate() {
            if let Some(what) = history_words(line) {
                bad.push(format!(
                    "{}:{} {what}: {}",
                    shown(&file),
                    i + 1,
                    line.trim()
                ));
            }
        }
    }
    assert!(bad.is_empty(), "{bad:#?}");
}

#[test]
fn the_history_rule_catches_what_it_is_for() {
    assert!(history_words("//! (issue: beyond the paper)").is_some());
    assert!(history_words("// see issue 6 for the numbers").is_some());
    assert!(history_words("measured in issues 12 and 14").is_some());
    assert!(history_words("as in ../shared/seed/paper.md").is_some());
    assert!(history_words("as the real-plant issue's table showed").is_some());
    assert!(history_words("at the session's last commit").is_some());
    assert!(history_words("measured 2026-12-18 at commit 32587ef").is_none());
    assert!(history_words("the tissue's sessile issuer").is_none());
    assert!(history_words("before the second round of edge checks").is_some());
    assert!(history_words("as the earlier stop measured").is_some());
    assert!(history_words("the review after them").is_some());
    assert!(history_words("(the module was 28 MB; now 2.6)").is_some());
    assert!(history_words("it was 3.5MB").is_some());
    assert!(history_words("(t / tau).round() as u64").is_none());
    assert!(history_words("the step was 3 rad off").is_none());
}

/// The types `docs/architecture.md` names in backticks: a word in camel
/// case (`ZdTracker`, `ZdTracker<P: Plant>`, `Plant::map` name `ZdTracker`,
/// `ZdTracker` and `Plant`).
fn named_types(text: &str) -> Vec<String> {
    text.split('`')
        .skip(1)
        .step_by(2)
        .filter_map(|t| {
            let first = t.split(['<', ':', '(', ' ', '{']).next()?;
            let camel = first.len() > 1
                && first.starts_with(|c: char| c.is_ascii_uppercase())
                && first.chars().all(|c| c.is_ascii_alphanumeric())
                && first.chars().any(|c| c.is_ascii_lowercase());
            camel.then(|| first.to_string())
        })
        .collect()
}

/// Every type declared in the workspace's sources (any visibility).
fn declared_types() -> std::collections::BTreeSet<String> {
    let mut out = std::collections::BTreeSet::new();
    for dir in ["crates", "xtask/src"] {
        for file in files(&root().join(dir), &[".rs"]) {
            let text = std::fs::read_to_string(&file).unwrap();
            for line in text.lines() {
                let t = line.trim_start();
                let t = t
                    .strip_prefix("pub ")
                    .or_else(|| t.strip_prefix("pub(crate) "))
                    .or_else(|| t.strip_prefix("pub(super) "))
                    .unwrap_or(t);
                let rest = ["struct ", "enum ", "trait ", "type "]
                    .iter()
                    .find_map(|k| t.strip_prefix(k));
                if let Some(rest) = rest {
                    let end = rest
                        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                        .unwrap_or(rest.len());
                    out.insert(rest[..end].to_string());
                }
            }
        }
    }
    out
}

#[test]
fn the_architecture_doc_names_only_types_that_exist() {
    let text = std::fs::read_to_string(root().join("docs/architecture.md")).unwrap();
    let named = named_types(&text);
    assert!(named.len() >= 50, "{named:?}");
    let mut declared = declared_types();
    // The standard library's, and the Python exception zd-py creates.
    declared.extend(["FromStr".to_string(), "TrackingError".to_string()]);
    let missing: Vec<&String> = named.iter().filter(|t| !declared.contains(*t)).collect();
    assert!(
        missing.is_empty(),
        "docs/architecture.md names types that no source declares: {missing:?}"
    );
    // The rule fails on a name nothing declares.
    assert_eq!(
        named_types("the `NoSuchTracker<P>` and `Plant::map`"),
        ["NoSuchTracker", "Plant"]
    );
    assert!(!declared.contains("NoSuchTracker"));
}

/// The paths `docs/architecture.md` names in backticks: tokens with a `/`
/// that end in a file extension or a `/`.
fn named_paths(text: &str) -> Vec<String> {
    let exts = [
        ".rs", ".md", ".toml", ".py", ".svg", ".png", ".dot", ".json", ".urdf", ".sh",
    ];
    text.split('`')
        .skip(1)
        .step_by(2)
        .filter(|t| t.contains('/') && !t.contains(' ') && !t.contains("::"))
        .filter(|t| t.ends_with('/') || exts.iter().any(|e| t.ends_with(e)))
        .map(str::to_string)
        .collect()
}

#[test]
fn the_architecture_doc_names_only_files_that_exist() {
    let text = std::fs::read_to_string(root().join("docs/architecture.md")).unwrap();
    let named = named_paths(&text);
    assert!(named.len() >= 20, "{named:?}");
    let missing: Vec<&String> = named
        .iter()
        .filter(|p| !root().join(p).exists() && !root().join("crates").join(p).exists())
        .collect();
    assert!(
        missing.is_empty(),
        "docs/architecture.md names files that do not exist (paths from the repository root or from crates/): {missing:?}"
    );
}

/// The libraries: what a user's code names. The Python package mirrors
/// Python's names on purpose, and the applications' types are their own.
const LIBRARIES: &[&str] = &[
    "zd-core",
    "zd-kinematics",
    "zd-collision",
    "zd-control",
    "zd-scenario",
    "zd-plot",
    "zd-replay",
    "zd-testkit",
    "zd-bench",
];

/// The type a line declares, if it declares one visible beyond its module
/// (`pub`, `pub(crate)`, `pub(super)`): struct, enum, trait or alias.
fn declared_type(line: &str) -> Option<&str> {
    let rest = line.trim_start().strip_prefix("pub")?;
    let rest = match rest.strip_prefix('(') {
        Some(r) => r.split_once(')')?.1,
        None => rest,
    };
    let rest = rest.trim_start();
    let rest = ["struct ", "enum ", "trait ", "type "]
        .iter()
        .find_map(|k| rest.strip_prefix(k))?;
    let end = rest
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    Some(&rest[..end])
}

#[test]
fn no_two_types_of_the_libraries_share_a_name() {
    let mut seen: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for lib in LIBRARIES {
        for file in files(&root().join("crates").join(lib).join("src"), &[".rs"]) {
            let text = std::fs::read_to_string(&file).unwrap();
            for (i, line) in text.lines().enumerate() {
                // Each crate's `Result<T>` shorthand is the convention of its error.
                match declared_type(line) {
                    Some(name) if name != "Result" => seen
                        .entry(name.to_string())
                        .or_default()
                        .push(format!("{}:{}", shown(&file), i + 1)),
                    _ => {}
                }
            }
        }
    }
    assert!(seen.len() > 100, "{} types", seen.len());
    let shared: Vec<_> = seen.iter().filter(|(_, at)| at.len() > 1).collect();
    assert!(shared.is_empty(), "types sharing a name: {shared:#?}");
}

#[test]
fn the_type_scanner_reads_declarations() {
    assert_eq!(declared_type("pub struct Law {"), Some("Law"));
    assert_eq!(
        declared_type("    pub(crate) enum Verdict {"),
        Some("Verdict")
    );
    assert_eq!(
        declared_type("pub type Result<T> = core::result::Result<T, E>;"),
        Some("Result")
    );
    assert_eq!(declared_type("pub trait Plant: Send {"), Some("Plant"));
    assert_eq!(declared_type("struct Private;"), None);
    assert_eq!(declared_type("pub fn law() {}"), None);
}

#[test]
fn no_deprecated_alias_is_exported() {
    let mut found = Vec::new();
    for lib in LIBRARIES {
        for file in files(&root().join("crates").join(lib).join("src"), &[".rs"]) {
            let text = std::fs::read_to_string(&file).unwrap();
            for (i, line) in text.lines().enumerate() {
                if line.trim_start().starts_with("#[deprecated") {
                    found.push(format!("{}:{}", shown(&file), i + 1));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "deprecated items still exported: {found:?}"
    );
}
