//! The `trajectory.json` of the default plan, as `tamp plan` writes it, is valid against the
//! JSON Schema shipped in the repository (`schemas/trajectory.schema.json`), and carries its
//! format version; the schema refuses a file without the version, with an unknown key, or with
//! a point of five joints; `tamp report` refuses a file of a newer format.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

fn schema() -> jsonschema::Validator {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas/trajectory.schema.json");
    let schema: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    jsonschema::validator_for(&schema).expect("the schema is a valid JSON Schema")
}

fn errors(v: &jsonschema::Validator, file: &Value) -> Vec<String> {
    v.iter_errors(file).map(|e| e.to_string()).collect()
}

#[test]
fn the_default_plans_trajectory_json_is_valid_against_the_shipped_schema() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(["plan", "--quiet", "-o", "out"])
        .current_dir(dir.path())
        .output()
        .expect("run tamp");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("out/trajectory.json")).unwrap();
    assert!(
        text.starts_with("{\n  \"format_version\": 1,\n"),
        "{:.80}",
        text
    );
    let file: Value = serde_json::from_str(&text).unwrap();
    let v = schema();
    assert_eq!(errors(&v, &file), Vec::<String>::new());

    // The schema decides: each of these breaks it.
    let mut no_version = file.clone();
    no_version.as_object_mut().unwrap().remove("format_version");
    let mut extra = file.clone();
    extra["comment"] = "mine".into();
    let mut five = file.clone();
    five["points"][3]["positions"].as_array_mut().unwrap().pop();
    let mut kind = file.clone();
    kind["events"][0]["kind"] = "grab".into();
    let mut no_summary_key = file.clone();
    no_summary_key["summary"]
        .as_object_mut()
        .unwrap()
        .remove("cycle_time");
    // A file of a newer format is refused by `tamp report`, which writes nothing.
    let mut newer = file.clone();
    newer["format_version"] = 2.into();
    std::fs::write(dir.path().join("newer.json"), newer.to_string()).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(["report", "newer.json", "-o", "newer.html"])
        .current_dir(dir.path())
        .output()
        .expect("run tamp");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("newer.json has format_version 2: this tamp reads format versions up to 1"),
        "{err}"
    );
    assert!(!dir.path().join("newer.html").exists());

    for (what, broken) in [
        ("no format_version", no_version),
        ("an unknown key", extra),
        ("five joints", five),
        ("an unknown event kind", kind),
        ("no cycle time", no_summary_key),
    ] {
        assert!(!errors(&v, &broken).is_empty(), "{what} passes the schema");
    }
}
