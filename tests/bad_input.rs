//! End to end, one table per family of bad input: cell numbers, the robot description (URDF and
//! sidecar), retime's input, flags, output paths. Each case asserts the exit code (2 bad input,
//! 1 infeasible) and that the message names the field (or flag) at fault.

use std::path::Path;
use std::process::{Command, Output};

fn tamp_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run tamp")
}

/// One case: the command line, the exit code expected, the words its message must hold.
struct Case<'a> {
    args: Vec<&'a str>,
    code: i32,
    names: &'a [&'a str],
}

fn case<'a>(args: &[&'a str], code: i32, names: &'a [&'a str]) -> Case<'a> {
    Case {
        args: args.to_vec(),
        code,
        names,
    }
}

/// Runs every case in `dir`: the exit code, each name in the message, no panic, a short message.
fn run_table(dir: &Path, cases: &[Case]) {
    let mut failures = Vec::new();
    for c in cases {
        let o = tamp_in(dir, &c.args);
        let err = String::from_utf8_lossy(&o.stderr);
        let missing: Vec<&&str> = c.names.iter().filter(|n| !err.contains(**n)).collect();
        if o.status.code() != Some(c.code) || !missing.is_empty() || err.contains("panicked") {
            failures.push(format!(
                "{:?}: exit {:?} (expected {}), missing {missing:?} in: {err}",
                c.args,
                o.status.code(),
                c.code
            ));
        }
        assert!(
            err.len() < 4000,
            "{:?}: a message of {} bytes",
            c.args,
            err.len()
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Writes `name` in `dir` with `text`.
fn put(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

const OBSTACLE: &str =
    "[[obstacles]]\nname = \"box\"\ncenter = [0.3, 0.5, 0.2]\nsize = [0.1, 0.1, 0.1]\n";

#[test]
fn cell_numbers_out_of_range_exit_2_naming_the_field() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    let cells: &[(&str, String, &[&str])] = &[
        ("thickness", "[discs]\nthickness = 1e-9\n".into(), &["discs.thickness", "1e-9"]),
        ("count", "[discs]\ncount = 0\n".into(), &["discs.count"]),
        ("vscale", "[limits]\nvelocity_scale = 1e-9\n".into(), &["limits.velocity_scale"]),
        ("jscale", "[limits]\njerk_scale = 1e-9\n".into(), &["limits.jerk_scale"]),
        ("period", "[motion]\nsample_period = 1e-9\n".into(), &["motion.sample_period"]),
        ("line", "[motion]\nline_speed = 1e-9\n".into(), &["motion.line_speed"]),
        (
            "vmax",
            "[limits]\nmax_velocity = [1e-9, 1, 1, 1, 1, 1]\n".into(),
            &["limits.max_velocity[0]"],
        ),
        (
            "vmax7",
            "[limits]\nmax_velocity = [1, 1, 1, 1, 1, 1, 1]\n".into(),
            &["limits.max_velocity", "7"],
        ),
        (
            "lower_alone",
            "[limits]\nlower = [3.0, -1, -1, -1, -1, -1]\n".into(),
            &["limits.lower[0]", "limits.upper"],
        ),
        (
            "upper_alone",
            "[limits]\nupper = [1, 1, 1, 1, 1, -6.2]\n".into(),
            &["limits.upper[5]", "limits.lower"],
        ),
        (
            "crossed",
            "[limits]\nlower = [0, 0, 0, 0, 0, 0]\nupper = [1, 1, -1, 1, 1, 1]\n".into(),
            &["limits.upper[2]"],
        ),
        (
            "far",
            OBSTACLE.replace("0.3, 0.5", "1e308, 0.5"),
            &["obstacles[0].center[0]"],
        ),
        (
            "tiny",
            OBSTACLE.replace("size = [0.1,", "size = [1e-9,"),
            &["obstacles[0].size[0]"],
        ),
        (
            "twice",
            format!("{OBSTACLE}{OBSTACLE}"),
            &["obstacles[1].name", "box"],
        ),
        (
            "unnamed",
            OBSTACLE.replace("\"box\"", "\"\""),
            &["obstacles[0].name"],
        ),
        (
            "reserved",
            OBSTACLE.replace("\"box\"", "\"bar_2\""),
            &["obstacles[0].name", "bar_2"],
        ),
        (
            "bar4",
            "[[bars]]\nposition = [0.5, -0.2, 0.0, 1.0]\n[[bars]]\nposition = [0.5, 0.0, 0.0]\n[[bars]]\nposition = [0.5, 0.2, 0.0]\n".into(),
            &["bars[0].position", "4"],
        ),
        (
            "floating",
            "[[bars]]\nposition = [0.5, -0.2, 0.5]\n[[bars]]\nposition = [0.5, 0.0, 0.0]\n[[bars]]\nposition = [0.5, 0.2, 0.0]\n".into(),
            &["bars[0].position[2]"],
        ),
        (
            "zone",
            "[[speed_zones]]\nname = \"z\"\ncenter = [0.5, 0, 0.2]\nsize = [0.2, 0.2, 0.2]\nmax_speed = 1e-9\n".into(),
            &["speed_zones[0].max_speed"],
        ),
        (
            "model",
            format!("[robot]\nmodel = \"{}\"\n", "x".repeat(100_000)),
            &["robot.model"],
        ),
    ];
    let mut cases = Vec::new();
    for (name, text, names) in cells {
        let file = format!("{name}.toml");
        put(r, &file, text);
        let json = format!("{name}.json");
        // the same cell as JSON names the same field (when TOML parses it into a cell)
        if let Ok(cell) = toml::from_str::<toml::Value>(text) {
            put(r, &json, &serde_json::to_string(&cell).unwrap());
        }
        for command in ["plan", "reach"] {
            let (file, json) = (leak(&file), leak(&json));
            let mut args = vec![command];
            if command == "plan" {
                args.extend(["-q", "-o", "out", "--cell"]);
            }
            cases.push(case(&[&args[..], &[file]].concat(), 2, names));
            if r.join(json).exists() {
                cases.push(case(&[&args[..], &[json]].concat(), 2, names));
            }
        }
    }
    run_table(r, &cases);
    assert!(!r.join("out").exists(), "a refused plan wrote its folder");
}

/// A `'static` copy of `s` (the cases borrow their arguments; a test leaks a few bytes).
fn leak(s: &str) -> &'static str {
    Box::leak(s.to_owned().into_boxed_str())
}

/// The built-in Agilus' description with one edit (from, to) of its URDF or of its sidecar,
/// written as `NAME.urdf`, `NAME.toml` and the cell `NAME_cell.toml` that uses them.
fn robot_files(
    dir: &Path,
    name: &str,
    urdf_edit: Option<(&str, &str)>,
    sidecar_edit: Option<(&str, &str)>,
) {
    let edit = |text: &str, e: Option<(&str, &str)>| match e {
        Some((from, to)) => {
            assert!(text.contains(from), "{name}: `{from}` is not in the file");
            text.replacen(from, to, 1)
        }
        None => text.to_owned(),
    };
    put(
        dir,
        &format!("{name}.urdf"),
        &edit(robots::AGILUS_URDF, urdf_edit),
    );
    put(
        dir,
        &format!("{name}.toml"),
        &edit(robots::AGILUS_SIDECAR, sidecar_edit),
    );
    put(
        dir,
        &format!("{name}_cell.toml"),
        &format!("[robot]\nurdf = \"{name}.urdf\"\nsidecar = \"{name}.toml\"\n"),
    );
}

/// One robot case: its name, the URDF edit, the sidecar edit, the words the message holds.
type RobotCase<'a> = (
    &'a str,
    Option<(&'a str, &'a str)>,
    Option<(&'a str, &'a str)>,
    &'a [&'a str],
);

#[test]
fn a_bad_robot_description_exits_2_naming_the_joint_and_the_field() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    let robots: &[RobotCase] = &[
        (
            "nan_velocity",
            Some(("velocity=\"6.283185307179586\"", "velocity=\"nan\"")),
            None,
            &["a1", "velocity"],
        ),
        (
            "no_limit",
            Some((
                "<limit lower=\"-2.0943951023931953\" upper=\"2.722713633111154\" velocity=\"6.283185307179586\" effort=\"0\"/>",
                "",
            )),
            None,
            &["a3", "limit"],
        ),
        (
            "twin",
            Some(("<joint name=\"a2\"", "<joint name=\"a1\"")),
            None,
            &["a1"],
        ),
        (
            "far_origin",
            Some(("<origin xyz=\"0.455 0 0\"", "<origin xyz=\"1e308 0 0\"")),
            None,
            &["a3", "origin"],
        ),
        ("opw", None, Some(("c2 = 0.455", "c2 = 0.6")), &["[opw]", "a1 … c4"]),
        (
            "accel",
            None,
            Some(("acceleration_per_velocity = 2.0", "acceleration_per_velocity = 1e-12")),
            &["acceleration_per_velocity"],
        ),
        (
            "opening",
            None,
            Some(("max_opening = 0.100", "max_opening = 1e9")),
            &["max_opening"],
        ),
        (
            "mesh",
            None,
            Some(("type = \"cuboid\"", "type = \"mesh\"")),
            &["mesh"],
        ),
        (
            "extent",
            None,
            Some(("half_extents = [0.168,", "half_extents = [-0.168,")),
            &["links[0].shapes[0].half_extents", "-0.168"],
        ),
    ];
    let mut cases = Vec::new();
    for (name, urdf, sidecar, names) in robots {
        robot_files(r, name, *urdf, *sidecar);
        let urdf_file = leak(&format!("{name}.urdf"));
        let sidecar_file = leak(&format!("{name}.toml"));
        let cell = leak(&format!("{name}_cell.toml"));
        let fk = [
            "fk",
            "--joints",
            "0,-1.57,1.57,0,0,0",
            "--robot",
            urdf_file,
            "--sidecar",
            sidecar_file,
        ];
        cases.push(case(&fk, 2, names));
        cases.push(case(&["plan", "-q", "-o", "out", "--cell", cell], 2, names));
        cases.push(case(&["reach", cell], 2, names));
    }
    run_table(r, &cases);
}

#[test]
fn bad_retime_input_exits_2_naming_the_field() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    let two = "[[0,-1.57,1.57,0,0,0],[0.5,-1.2,1.3,0.2,0.4,0.1]]";
    let inputs: &[(&str, String, &[&str])] = &[
        (
            "one",
            "{\"waypoints\": [[0,0,0,0,0,0]]}".into(),
            &["waypoint"],
        ),
        (
            "five",
            "{\"waypoints\": [[0,0,0,0,0],[1,1,1,1,1]]}".into(),
            &["waypoint 0", "5"],
        ),
        (
            "text",
            "{\"waypoints\": [[0,0,0,0,0,\"a\"]]}".into(),
            &["retime input"],
        ),
        (
            "nan",
            format!("{{\"waypoints\": {}}}", two.replace("0.4", "NaN")),
            &["retime input"],
        ),
        (
            "huge",
            format!("{{\"waypoints\": {}}}", two.replace("0.4", "1e300")),
            &["waypoint 1", "A5"],
        ),
        (
            "stops",
            format!("{{\"waypoints\": {two}, \"stops\": [true]}}"),
            &["stop"],
        ),
        (
            "unknown",
            format!("{{\"waypoints\": {two}, \"speed\": 1}}"),
            &["speed"],
        ),
        (
            "vel",
            format!("{{\"waypoints\": {two}, \"max_velocity\": [1e-100]}}"),
            &["max_velocity"],
        ),
        (
            "acc",
            format!("{{\"waypoints\": {two}, \"max_acceleration\": [1e-12]}}"),
            &["max_acceleration"],
        ),
        (
            "jerk",
            format!("{{\"waypoints\": {two}, \"max_jerk\": [1, 2]}}"),
            &["max_jerk", "2"],
        ),
        (
            "jerk0",
            format!("{{\"waypoints\": {two}, \"max_jerk\": [0]}}"),
            &["max_jerk"],
        ),
    ];
    let mut cases = Vec::new();
    for (name, text, names) in inputs {
        let file = leak(&format!("{name}.json"));
        put(r, file, text);
        cases.push(case(&["retime", file, "-o", "out.json"], 2, names));
    }
    run_table(r, &cases);
    assert!(
        !r.join("out.json").exists(),
        "a refused retime wrote its output"
    );
}

#[test]
fn bad_flags_exit_2_naming_the_flag() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    put(
        r,
        "in.json",
        "{\"waypoints\": [[0,-1.57,1.57,0,0,0],[0.5,-1.2,1.3,0.2,0.4,0.1]]}",
    );
    let retime =
        |extra: &[&'static str]| [&["retime", "in.json", "-o", "o.json"][..], extra].concat();
    put(
        r,
        "slow.toml",
        "[discs]\ncount = 12\nthickness = 0.005\n[motion]\nline_speed = 0.001\napproach_height = 0.5\nsample_period = 0.001\n",
    );
    let cases = vec![
        case(&retime(&["--period", "-1"]), 2, &["--period", "-1"]),
        case(&retime(&["--period", "1e-9"]), 2, &["period"]),
        case(&retime(&["--period", "nan"]), 2, &["--period"]),
        case(&retime(&["--via-tolerance", "-0.1"]), 2, &["via"]),
        case(&retime(&["--max-velocity", "1e-100"]), 2, &["max_velocity"]),
        case(&retime(&["--max-velocity", "1e-300"]), 2, &["max_velocity"]),
        case(
            &retime(&["--max-acceleration", "1e-100"]),
            2,
            &["max_acceleration"],
        ),
        case(
            &retime(&["--acceleration-scale", "1e-300"]),
            2,
            &["--acceleration-scale"],
        ),
        case(
            &retime(&["--velocity-scale", "-1"]),
            2,
            &["--velocity-scale", "-1"],
        ),
        case(&retime(&["--max-jerk", "1e-100"]), 2, &["max_jerk"]),
        case(
            &["plan", "-q", "-o", "p", "--max-velocity", "1e-300"],
            2,
            &["max_velocity"],
        ),
        case(
            &["plan", "-q", "-o", "p", "--velocity-scale", "1e-300"],
            2,
            &["--velocity-scale"],
        ),
        case(&["plan", "-q", "-o", "p", "--discs", "-1"], 2, &["--discs"]),
        case(&["plan", "-q", "-o", "p", "--discs", "100"], 2, &["discs"]),
        case(&["reach", "--sweep", "x=-1e308:1e308:1,y=0:0:1"], 2, &["x"]),
        case(
            &["reach", "--sweep", "x=0.4:0.6:1e-9,y=0:0:1"],
            2,
            &["x", "step"],
        ),
        case(&["reach", "--bar", "-1"], 2, &["--bar"]),
        case(&["fk", "--joints", "0,0,0,0,0,1e308"], 2, &["A6"]),
        case(&["ik", "--pose", "500,0,500,0,90,1e308"], 2, &["--pose"]),
        case(
            &["learn", "--discs", "2", "--gamma", "-1"],
            2,
            &["gamma", "-1"],
        ),
        case(
            &["report", "in.json", "--frame-period", "-1"],
            2,
            &["--frame-period", "-1"],
        ),
        case(
            &["report", "in.json", "--frame-period", "1e-5"],
            2,
            &["--frame-period", "1e-5"],
        ),
        // work over the budget, refused before it starts, naming the cause and the estimate
        case(
            &["plan", "-q", "-o", "p", "--cell", "slow.toml"],
            2,
            &[
                "samples of the plan",
                "estimate",
                "budget",
                "motion.line_speed",
                "12 discs",
            ],
        ),
    ];
    run_table(r, &cases);
    assert!(!r.join("p").exists() && !r.join("o.json").exists());
}

#[test]
fn an_output_that_is_an_input_or_another_output_exits_2_before_any_work() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    put(r, "cell.toml", "[discs]\ncount = 1\n");
    put(
        r,
        "in.json",
        "{\"waypoints\": [[0,-1.57,1.57,0,0,0],[0.5,-1.2,1.3,0.2,0.4,0.1]]}",
    );
    let cases = vec![
        case(&["retime", "in.json", "-o", "in.json"], 2, &["in.json"]),
        case(&["retime", "in.json", "-o", "./in.json"], 2, &["in.json"]),
        case(&["report", "in.json", "-o", "in.json"], 2, &["in.json"]),
        case(
            &[
                "reach",
                "cell.toml",
                "--sweep",
                "x=0.4:0.5:0.05,y=0:0:1",
                "--csv",
                "cell.toml",
            ],
            2,
            &["cell.toml"],
        ),
        case(
            &[
                "reach",
                "--sweep",
                "x=0.4:0.5:0.05,y=0:0:1",
                "--csv",
                "s.x",
                "--svg",
                "s.x",
            ],
            2,
            &["s.x"],
        ),
        case(
            &["plan", "-q", "--cell", "cell.toml", "-o", "cell.toml"],
            2,
            &["cell.toml"],
        ),
        case(&["plan", "-q", "--cell", "cell.toml", "-o", "."], 2, &["."]),
    ];
    run_table(r, &cases);
    let cell = std::fs::read_to_string(r.join("cell.toml")).unwrap();
    assert_eq!(cell, "[discs]\ncount = 1\n", "the cell was overwritten");
    assert!(std::fs::read_to_string(r.join("in.json"))
        .unwrap()
        .contains("waypoints"));
    assert!(!r.join("s.x").exists());
}
