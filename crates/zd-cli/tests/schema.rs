//! `zd schema` (docs/scenario.md): the JSON Schema of a scenario file, the
//! copy in docs/ kept equal to it, and the reference naming every key.

mod common;

use std::collections::BTreeSet;

use common::{repo, zd};

fn printed() -> String {
    let out = zd(&["schema"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Every property name of every object in the schema, with the table it
/// is in (`""` for the top level).
fn keys(schema: &serde_json::Value) -> BTreeSet<(String, String)> {
    let mut out = BTreeSet::new();
    let mut add = |table: &str, v: &serde_json::Value| {
        for k in v["properties"]
            .as_object()
            .into_iter()
            .flatten()
            .map(|(k, _)| k)
        {
            out.insert((table.to_string(), k.clone()));
        }
    };
    add("", schema);
    for (name, def) in schema["$defs"].as_object().unwrap() {
        add(name, def);
    }
    out
}

#[test]
fn zd_schema_prints_the_schema_that_docs_holds() {
    let text = printed();
    let schema: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(
        schema["$schema"],
        "https://json-schema.org/draft/2020-12/schema"
    );
    assert_eq!(
        schema["additionalProperties"], false,
        "unknown keys are refused"
    );
    let required: Vec<&str> = schema["required"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(required, ["tau", "duration", "algorithms", "path"]);
    // Every table refuses unknown keys too, and serde's aliases are there.
    for (name, def) in schema["$defs"].as_object().unwrap() {
        if def.get("properties").is_some() {
            assert_eq!(def["additionalProperties"], false, "{name}");
        }
    }
    assert!(schema["$defs"]["PathSpec"]["properties"]["duration"].is_object());
    assert!(schema["$defs"]["GeometrySpec"]["properties"]["base"].is_object());
    let copy = std::fs::read_to_string(repo().join("docs/scenario.schema.json")).unwrap();
    assert!(
        copy == text,
        "docs/scenario.schema.json differs from `zd schema`: run `zd schema > docs/scenario.schema.json`"
    );
}

/// The keys of `schema` that `doc` does not name as `` `key` `` (or, for a
/// table, `` `[key]` ``).
fn unnamed(schema: &serde_json::Value, doc: &str) -> Vec<String> {
    keys(schema)
        .into_iter()
        .filter(|(_, k)| !doc.contains(&format!("`{k}`")) && !doc.contains(&format!("`[{k}]`")))
        .map(|(t, k)| format!("{t}.{k}"))
        .collect()
}

#[test]
fn docs_scenario_md_names_every_key_of_the_schema() {
    let schema: serde_json::Value = serde_json::from_str(&printed()).unwrap();
    let doc = std::fs::read_to_string(repo().join("docs/scenario.md")).unwrap();
    let missing = unnamed(&schema, &doc);
    assert!(
        missing.is_empty(),
        "docs/scenario.md does not name {missing:?}"
    );
    // The rule fails when a key is left out.
    let fewer = doc.replace("`quantization`", "quantization");
    assert_eq!(unnamed(&schema, &fewer), ["PlantSpec.quantization"]);
}

#[test]
fn every_serde_alias_of_a_scenario_table_is_in_the_schema() {
    // The aliases the readers take (schemars leaves them out; the schema
    // adds them from its table): each must be a property of the schema.
    let schema: serde_json::Value = serde_json::from_str(&printed()).unwrap();
    let names: BTreeSet<String> = keys(&schema).into_iter().map(|(_, k)| k).collect();
    let sources = [
        "crates/zd-control/src/path/spec.rs",
        "crates/zd-kinematics/src/stewart/spec.rs",
        "crates/zd-control/src/tracker/health.rs",
        "crates/zd-scenario/src/scenario/schema.rs",
    ];
    let mut aliases = Vec::new();
    for file in sources {
        let text = std::fs::read_to_string(repo().join(file)).unwrap();
        for part in text.split("alias = \"").skip(1) {
            aliases.push(part.split('"').next().unwrap().to_string());
        }
    }
    assert_eq!(aliases.len(), 3, "{aliases:?}");
    let missing: Vec<&String> = aliases.iter().filter(|a| !names.contains(*a)).collect();
    assert!(missing.is_empty(), "aliases the schema lacks: {missing:?}");
}
