//! Every number of the cell has a physical range, checked at load with the field's path; fixed
//! arrays are exactly that long in TOML and JSON. One table per family of bad input.

use planner::cell::Cell;

/// Loads `toml` (parse and validate) and returns the error message.
fn refused(toml: &str) -> String {
    match Cell::from_toml_str(toml) {
        Err(e) => format!("{e}: {}", e.source_chain()),
        Ok(cell) => match cell.validate() {
            Err(e) => e.to_string(),
            Ok(()) => panic!("accepted: {toml}"),
        },
    }
}

trait Chain {
    fn source_chain(&self) -> String;
}

impl<E: std::error::Error> Chain for E {
    fn source_chain(&self) -> String {
        let mut out = String::new();
        let mut s = self.source();
        while let Some(e) = s {
            out.push_str(&e.to_string());
            s = e.source();
        }
        out
    }
}

#[test]
fn numbers_out_of_their_physical_range_are_named_with_the_range() {
    let cases = [
        (
            "[limits]\nvelocity_scale = 1e-9\n",
            "limits.velocity_scale = 1e-9: expected 0.001 … 1",
        ),
        ("[limits]\njerk_scale = 1e-9\n", "limits.jerk_scale = 1e-9"),
        (
            "[limits]\nmax_velocity = [1, 1, 1e-9, 1, 1, 1]\n",
            "limits.max_velocity[2] = 1e-9",
        ),
        (
            "[motion]\nsample_period = 1e-9\n",
            "motion.sample_period = 1e-9: expected 0.001 … 0.1 s",
        ),
        ("[motion]\nline_speed = 1e-9\n", "motion.line_speed = 1e-9"),
        ("[discs]\nthickness = 1e-9\n", "discs.thickness = 1e-9"),
        (
            "[[obstacles]]\nname = \"o\"\ncenter = [1e308, 0, 0]\nsize = [0.1, 0.1, 0.1]\n",
            "obstacles[0].center[0] = 1e308: expected -100 … 100 m",
        ),
        (
            "[robot.base_pose]\nxyz = [0, 0, 1e300]\n",
            "robot.base_pose.xyz[2] = 1e300",
        ),
        (
            "[limits]\nupper = [1, 1, 1, 1, 1, 1e308]\n",
            "limits.upper[5] = 1e308",
        ),
    ];
    for (toml, needle) in cases {
        let e = refused(toml);
        assert!(e.contains(needle), "{e}\n(wanted {needle})");
        assert!(e.len() < 300, "{e}");
    }
}

#[test]
fn bars_stand_on_the_table() {
    let e = refused("[[bars]]\nposition = [0.5, -0.2, 0.5]\n[[bars]]\nposition = [0.5, 0.0, 0.0]\n[[bars]]\nposition = [0.5, 0.2, 0.0]\n");
    assert!(
        e.contains("bars[0].position[2] = 0.5") && e.contains("stands on the table"),
        "{e}"
    );
}

#[test]
fn fixed_arrays_are_exactly_that_long_in_toml_and_json() {
    for toml in [
        "[[bars]]\nposition = [0.5, -0.2, 0.0, 7.0]\n",
        "[limits]\nmax_velocity = [1, 1, 1, 1, 1, 1, 1]\n",
        "[limits]\nmax_velocity = [1, 1, 1, 1, 1]\n",
        "[table]\ncenter = [0.5]\n",
    ] {
        let e = refused(toml);
        assert!(e.contains("expected exactly"), "{e}");
    }
    let json = r#"{"limits": {"max_velocity": [1, 1, 1, 1, 1, 1, 1]}}"#;
    let e = Cell::from_json_str(json).unwrap_err();
    let e = format!("{e}: {}", e.source_chain());
    assert!(e.contains("expected exactly 6 numbers"), "{e}");
    assert!(!e.contains("trailing characters"), "{e}");
}
