//! Reading a layout: TOML or JSON text, a file (robot paths made relative to it), and the
//! JSON Schema of the format.

use std::path::{Path, PathBuf};

use super::{Cell, CellError};

impl Cell {
    /// Parses a layout from TOML text (unknown fields are errors) without validating it.
    pub fn from_toml_str(text: &str) -> Result<Cell, CellError> {
        toml::from_str(text).map_err(|e| CellError::Parse {
            path: PathBuf::from("<toml>"),
            source: Box::new(e),
        })
    }

    /// Parses a layout from JSON text without validating it.
    pub fn from_json_str(text: &str) -> Result<Cell, CellError> {
        serde_json::from_str(text).map_err(|e| CellError::Parse {
            path: PathBuf::from("<json>"),
            source: Box::new(e),
        })
    }

    /// Reads a layout file (`.json` as JSON, anything else as TOML), makes its robot paths
    /// relative to the file's folder, and validates it.
    pub fn load(path: &Path) -> Result<Cell, CellError> {
        let text = std::fs::read_to_string(path).map_err(|source| CellError::Read {
            path: path.to_owned(),
            source,
        })?;
        let is_json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("json"));
        let parsed = if is_json {
            serde_json::from_str(&text).map_err(|e| Box::new(e) as Box<_>)
        } else {
            toml::from_str(&text).map_err(|e| Box::new(e) as Box<_>)
        };
        let mut cell: Cell = parsed.map_err(|source| CellError::Parse {
            path: path.to_owned(),
            source,
        })?;
        let dir = path.parent().unwrap_or(Path::new(""));
        for p in [&mut cell.robot.urdf, &mut cell.robot.sidecar]
            .into_iter()
            .flatten()
        {
            if p.is_relative() {
                *p = dir.join(&*p);
            }
        }
        cell.validate()?;
        Ok(cell)
    }

    /// The JSON Schema of the layout file (what `cells/cell.schema.json` holds).
    pub fn json_schema() -> String {
        let schema = schemars::schema_for!(Cell);
        let mut text = serde_json::to_string_pretty(&schema).unwrap_or_default();
        text.push('\n');
        text
    }
}

#[cfg(test)]
mod tests {
    use super::super::*;
    use std::path::{Path, PathBuf};

    fn err(cell: &Cell) -> String {
        cell.validate().unwrap_err().to_string()
    }

    #[test]
    fn unknown_fields_and_robot_conflicts_are_rejected() {
        let e = Cell::from_toml_str("[bars]\nfoo = 1\n").unwrap_err();
        assert!(format!("{e:#}").contains("parse"));
        let e = Cell::from_toml_str("[discs]\ncuont = 3\n").unwrap_err();
        let chain = format!("{}", std::error::Error::source(&e).unwrap());
        assert!(chain.contains("cuont"), "{chain}");
        let cell = Cell::from_toml_str("[robot]\nmodel = \"ur5\"\n").unwrap();
        assert!(err(&cell).contains("ur5"));
        let cell = Cell::from_toml_str(
            "[robot]\nmodel = \"agilus\"\nurdf = \"a.urdf\"\nsidecar = \"a.toml\"\n",
        )
        .unwrap();
        assert!(err(&cell).contains("not both"));
    }

    #[test]
    fn json_round_trip_keeps_the_cell() {
        let cell = Cell::default().resolved();
        let text = serde_json::to_string(&cell).unwrap();
        assert_eq!(Cell::from_json_str(&text).unwrap(), cell);
    }

    fn repo_file(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(name)
    }

    #[test]
    fn cells_default_toml_equals_the_built_in_default() {
        let path = repo_file("cells/default.toml");
        let cell = Cell::load(&path).unwrap();
        assert_eq!(cell, Cell::default());
    }

    #[test]
    fn committed_schema_is_the_generated_one() {
        let path = repo_file("cells/cell.schema.json");
        let generated = Cell::json_schema();
        if std::env::var_os("TAMP_UPDATE_SCHEMA").is_some() {
            std::fs::write(&path, &generated).unwrap();
        }
        let committed = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            committed, generated,
            "cells/cell.schema.json is stale: rerun with TAMP_UPDATE_SCHEMA=1"
        );
        let schema: serde_json::Value = serde_json::from_str(&committed).unwrap();
        assert_eq!(schema["additionalProperties"], serde_json::json!(false));
        for key in [
            "robot",
            "tool",
            "table",
            "bars",
            "discs",
            "motion",
            "clearances",
            "limits",
            "places",
            "parts",
            "task",
        ] {
            assert!(schema["properties"].get(key).is_some(), "{key} missing");
        }
    }

    #[test]
    fn a_stacking_cell_reads_from_toml_and_json_alike() {
        let cell = Cell::load(&repo_file("cells/assembly.toml")).unwrap();
        assert!(cell.is_stacking());
        assert_eq!(cell.parts[3].name, "cap");
        assert_eq!(cell.places[4].kind, PlaceShape::Flat);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("assembly.json");
        std::fs::write(&path, serde_json::to_string_pretty(&cell).unwrap()).unwrap();
        assert_eq!(Cell::load(&path).unwrap(), cell);
        let task = cell.stacking_task().unwrap();
        assert_eq!(task.parts[0].size, 60, "the base's rank is its width in mm");
        assert_eq!(task.task.rules.before.len(), 2);
        // a key of the task section that does not exist is an error
        let text = std::fs::read_to_string(repo_file("cells/assembly.toml")).unwrap();
        let bad = text.replace("goal.at", "goal.somewhere");
        assert!(Cell::from_toml_str(&bad).is_err());
    }

    #[test]
    fn json_layout_is_accepted_by_load() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cell.json");
        let mut cell = Cell::default();
        cell.discs.count = 4;
        std::fs::write(&path, serde_json::to_string_pretty(&cell).unwrap()).unwrap();
        assert_eq!(Cell::load(&path).unwrap(), cell);
    }
}
