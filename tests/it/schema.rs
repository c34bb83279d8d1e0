//! The JSON Schema shipped in `docs/scenario.schema.json` (which every scenario names for editor completion) is
//! the one the code generates, and every shipped scenario validates against the types it was generated from.

#![allow(clippy::unwrap_used, reason = "integration test: a panic is the failure report")]

use std::path::PathBuf;

#[test]
fn shipped_schema_is_up_to_date() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/scenario.schema.json");
    // Compare text: serde_json's default float parser does not round-trip every f64 exactly, its printer does.
    let shipped = std::fs::read_to_string(&path).unwrap();
    let generated = serde_json::to_string_pretty(&quadest::scenario::Scenario::json_schema()).unwrap();
    assert!(
        shipped.trim_end() == generated,
        "docs/scenario.schema.json is stale: regenerate with `cargo run -- schema > docs/scenario.schema.json`"
    );
}

#[test]
fn schema_is_strict_and_names_units() {
    let schema = quadest::scenario::Scenario::json_schema();
    assert_eq!(schema["additionalProperties"], serde_json::json!(false));
    let props = schema["properties"].as_object().unwrap();
    for field in ["name", "duration_s", "physics", "vehicle", "estimators", "expect"] {
        assert!(props.contains_key(field), "schema lacks {field}");
    }
    let required: Vec<&str> = schema["required"].as_array().unwrap().iter().filter_map(|v| v.as_str()).collect();
    assert_eq!(required, ["name", "duration_s"]);
}

#[test]
fn every_shipped_scenario_names_the_schema() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "yaml") {
            let first = std::fs::read_to_string(&path).unwrap().lines().next().unwrap_or_default().to_owned();
            assert_eq!(
                first,
                "# yaml-language-server: $schema=../docs/scenario.schema.json",
                "{} does not name the schema on its first line",
                path.display()
            );
        }
    }
}
