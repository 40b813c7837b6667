//! The JSON Schemas of every `--format json` output (`docs/schema/`):
//! generated from the output types and compared with the committed files,
//! and real outputs of every command validated against them.
//!
//! After changing an output type, regenerate the committed schemas with
//! `STSC_UPDATE_SCHEMAS=1 cargo test --test suite json_schema` and review the diff.

use crate::common;

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use serde_json::Value;

fn stsc() -> Command {
    Command::cargo_bin("stsc").unwrap()
}

fn schema_dir() -> PathBuf {
    common::root().join("docs/schema")
}

#[test]
fn committed_schemas_are_the_generated_ones() {
    let update = std::env::var_os("STSC_UPDATE_SCHEMAS").is_some_and(|v| v == "1");
    let mut stale = Vec::new();
    for (file, _, generated) in stsc::schema::schemas() {
        let path = schema_dir().join(file);
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        if committed != generated {
            if update {
                std::fs::create_dir_all(schema_dir()).unwrap();
                std::fs::write(&path, &generated).unwrap();
            } else {
                stale.push(file);
            }
        }
    }
    assert!(
        stale.is_empty(),
        "{stale:?} differ from the schemas the output types give; review and run \
         `STSC_UPDATE_SCHEMAS=1 cargo test --test suite json_schema`"
    );
}

#[test]
fn schemas_are_valid_json_schemas_without_rust_shapes() {
    for (file, _, text) in stsc::schema::schemas() {
        let schema: Value = serde_json::from_str(&text).unwrap();
        assert!(jsonschema::meta::is_valid(&schema), "{file} is not a valid JSON Schema");
        // An externally tagged enum would show as an object whose one
        // property is a variant's name (`Ok`, `Err`, `Checked`); stsc's
        // names are snake_case.
        let mut names = Vec::new();
        property_names(&schema, &mut names);
        let odd: Vec<_> = names.iter().filter(|n| n.chars().any(|c| c.is_ascii_uppercase())).collect();
        assert!(odd.is_empty(), "{file}: properties {odd:?}");
        assert!(!text.contains("\"null\""), "{file} allows null somewhere");
    }
}

fn property_names(schema: &Value, out: &mut Vec<String>) {
    match schema {
        Value::Object(map) => {
            for (key, value) in map {
                if key == "properties" {
                    if let Value::Object(properties) = value {
                        out.extend(properties.keys().cloned());
                    }
                }
                property_names(value, out);
            }
        }
        Value::Array(items) => items.iter().for_each(|v| property_names(v, out)),
        _ => {}
    }
}

/// The committed schema `file`, made strict for the test: every object
/// described by properties alone admits no others, so an output field the
/// schema does not document fails too.
fn strict_schema(file: &str) -> Value {
    let text = std::fs::read_to_string(schema_dir().join(file)).unwrap();
    let mut schema: Value = serde_json::from_str(&text).unwrap();
    let mut open = Vec::new();
    combined_refs(&schema, false, &mut open);
    close_objects(&mut schema, &open);
    schema
}

/// Adds `unevaluatedProperties: false` to every object schema with
/// properties, except the items of a combination (`allOf`, `anyOf`,
/// `oneOf`) and the definitions such an item refers to, which the
/// combination's siblings complete (a flattened enum's variants).
fn close_objects(schema: &mut Value, open_refs: &[String]) {
    match schema {
        Value::Object(map) => {
            if map.contains_key("properties") {
                map.entry("unevaluatedProperties").or_insert(Value::Bool(false));
            }
            for (key, value) in map.iter_mut() {
                match (key.as_str(), value) {
                    ("allOf" | "anyOf" | "oneOf", Value::Array(items)) => {
                        for item in items {
                            if let Value::Object(item) = item {
                                for (k, v) in item.iter_mut() {
                                    if k != "$ref" {
                                        close_objects(v, open_refs);
                                    }
                                }
                            }
                        }
                    }
                    ("$defs", Value::Object(defs)) => {
                        for (name, def) in defs.iter_mut() {
                            if !open_refs.contains(name) {
                                close_objects(def, open_refs);
                            }
                        }
                    }
                    (_, value) => close_objects(value, open_refs),
                }
            }
        }
        Value::Array(items) => items.iter_mut().for_each(|v| close_objects(v, open_refs)),
        _ => {}
    }
}

/// The definitions referred to from the items of a combination.
fn combined_refs(schema: &Value, inside: bool, out: &mut Vec<String>) {
    match schema {
        Value::Object(map) => {
            if inside {
                if let Some(Value::String(r)) = map.get("$ref") {
                    out.push(r.trim_start_matches("#/$defs/").to_string());
                }
            }
            for (key, value) in map {
                let items = matches!(key.as_str(), "allOf" | "anyOf" | "oneOf");
                match value {
                    Value::Array(list) if items => list.iter().for_each(|v| combined_refs(v, true, out)),
                    _ => combined_refs(value, false, out),
                }
            }
        }
        Value::Array(items) => items.iter().for_each(|v| combined_refs(v, false, out)),
        _ => {}
    }
}

/// Validates `output` (what `command` printed) against the committed
/// `file`, and checks it for Rust shapes.
fn assert_valid(file: &str, command: &str, output: &[u8]) -> Value {
    let text = std::str::from_utf8(output).unwrap();
    for shape in ["{\"Ok\"", "{\"Err\"", "\"Ok\":", "\"Err\":", "\"Some\"", "\"None\""] {
        assert!(!text.replace(char::is_whitespace, "").contains(shape), "`{command}` writes {shape}:\n{text}");
    }
    let instance: Value = serde_json::from_str(text).unwrap_or_else(|e| panic!("`{command}`: {e}\n{text}"));
    assert!(!text.contains(": null"), "`{command}` writes null:\n{text}");
    let validator = jsonschema::validator_for(&strict_schema(file)).unwrap();
    let errors: Vec<String> =
        validator.iter_errors(&instance).map(|e| format!("{} at {}", e, e.instance_path())).take(10).collect();
    assert!(errors.is_empty(), "`{command}` does not match {file}:\n{}", errors.join("\n"));
    // The schema is strict enough to notice a field it does not document.
    let mut extra = instance.clone();
    let object = if extra.is_array() { &mut extra[0] } else { &mut extra };
    object.as_object_mut().unwrap().insert("undocumented".into(), Value::Bool(true));
    assert!(!validator.is_valid(&extra), "{file} accepts an undocumented field");
    instance
}

fn run(args: &[&str]) -> Vec<u8> {
    stsc().args(args).assert().success().get_output().stdout.clone()
}

#[test]
fn compile_outputs_match_their_schema() {
    for extra in [&[][..], &["--motion", "sit", "--model", "paper"]] {
        let mut args = vec!["compile", "--chair", "11", "--format", "json", "-q", "-o", "-"];
        args.extend(extra);
        let report = assert_valid("compile.schema.json", &args.join(" "), &run(&args));
        assert_eq!(report["schema"], 1);
    }
}

#[test]
fn check_outputs_match_their_schema() {
    let dir = tempfile::tempdir().unwrap();
    let xar = dir.path().join("stand.xar");
    stsc().args(["compile", "--chair", "11", "-q", "-o"]).arg(&xar).assert().success();
    let xar = xar.to_str().unwrap();
    let plain = assert_valid("check.schema.json", "check", &run(&["check", xar, "--format", "json"]));
    assert!(plain.get("samples").is_none(), "samples only with --samples");
    let with =
        assert_valid("check.schema.json", "check --samples", &run(&["check", xar, "--format", "json", "--samples"]));
    assert!(with["samples"].as_array().is_some_and(|s| s.len() > 100));
    assert_valid("check.schema.json", "check --chair", &run(&["check", "--chair", "10", "--format", "json"]));
}

/// `stsc inspect --format json` of each file matches the schema; returns
/// how many inspected (a file stsc cannot read is skipped).
fn inspect_outputs_are_valid(files: &[PathBuf]) -> usize {
    let mut checked = 0;
    for file in files {
        let out = stsc().args(["inspect", "--format", "json"]).arg(file).output().unwrap();
        if out.status.success() {
            assert_valid("inspect.schema.json", &format!("inspect {}", file.display()), &out.stdout);
            checked += 1;
        }
    }
    checked
}

#[test]
fn inspect_outputs_match_their_schema() {
    let dir = tempfile::tempdir().unwrap();
    let xar = dir.path().join("stand.xar");
    stsc().args(["compile", "--chair", "11", "-q", "-o"]).arg(&xar).assert().success();
    assert_eq!(inspect_outputs_are_valid(&[xar]), 1, "the compiled behaviour inspects");
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn inspect_outputs_of_corpus_files_match_their_schema() {
    let corpus = common::corpus();
    let mut files: Vec<PathBuf> = Vec::new();
    for sub in ["xar", "python-bezier", "other"] {
        let mut some: Vec<PathBuf> =
            std::fs::read_dir(corpus.join(sub)).into_iter().flatten().flatten().map(|e| e.path()).collect();
        some.sort();
        files.extend(some.into_iter().take(6));
    }
    let checked = inspect_outputs_are_valid(&files);
    assert!(checked >= 6, "only {checked} of the corpus files {files:?} inspected");
}

#[test]
fn sweep_outputs_match_their_schema() {
    // 4 cm is out of NAO's reach: a failed row beside checked ones.
    let out = run(&["sweep", "--chair", "4..12", "--step", "4", "--format", "json"]);
    let rows = assert_valid("sweep.schema.json", "sweep", &out);
    let rows = rows.as_array().unwrap();
    assert_eq!(rows[0]["outcome"], "failed");
    assert_eq!(rows[0]["exit_status"], 2);
    assert!(rows[0]["error"].as_str().unwrap().contains("`nao-v5` cannot sit on the 4 cm stool"), "{}", rows[0]);
    assert_eq!(rows[2]["outcome"], "checked");
    assert!(rows[2]["verdict"].is_string() && rows[2]["seated_knee_rad"].is_number(), "{}", rows[2]);
    let simulated = run(&["sweep", "--chair", "11..11", "--format", "json", "--simulate"]);
    let rows = assert_valid("sweep.schema.json", "sweep --simulate", &simulated);
    assert!(rows[0]["simulated"]["verdict"].is_string(), "{}", rows[0]);
    // The map: both coordinates in every row, refused cells among them.
    let map =
        run(&["sweep", "--chair", "11..11", "--ankle-from-edge", "-2..6", "--ankle-step", "8", "--format", "json"]);
    let rows = assert_valid("sweep.schema.json", "sweep --ankle-from-edge", &map);
    assert_eq!(rows[0]["ankle_from_edge_m"], -0.02);
    assert_eq!(rows[0]["outcome"], "failed");
    assert_eq!(rows[1]["ankle_from_edge_m"], 0.06);
}

#[test]
fn simulate_outputs_match_their_schema() {
    let compiled = assert_valid(
        "simulate.schema.json",
        "simulate",
        &run(&["simulate", "--chair", "11", "--format", "json", "-q"]),
    );
    assert!(compiled["kinematic_check"]["verdict"].is_string());
    let dir = tempfile::tempdir().unwrap();
    let xar = dir.path().join("stand.xar");
    stsc().args(["compile", "--chair", "11", "-q", "-o"]).arg(&xar).assert().success();
    let file = run(&["simulate", Path::new(&xar).to_str().unwrap(), "--chair", "11", "--format", "json", "-q"]);
    let file = assert_valid("simulate.schema.json", "simulate FILE", &file);
    assert!(file.get("kinematic_check").is_none(), "a file has no kinematic check in the report");
    let trials = run(&["simulate", "--chair", "11", "--trials", "2", "--seed", "3", "--format", "json", "-q"]);
    let trials = assert_valid("trials.schema.json", "simulate --trials", &trials);
    assert_eq!(trials["trials"]["trials"], 2);
}
