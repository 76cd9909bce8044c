//! `tamp plan` with a robot whose geometry defines no KUKA Status and Turn (A3 turned
//! perpendicular to A2: no planar arm, no stretched A3): refused before any work with exit 2,
//! the message naming the robot and what its geometry lacks, and no output folder written.
//! The sidecar has no `[opw]` table (OPW cannot describe the turned arm).

use std::path::Path;
use std::process::{Command, Output};

fn tamp(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run tamp")
}

#[test]
fn a_robot_without_kuka_status_is_refused_with_exit_2_and_nothing_written() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path();
    // the built-in Agilus as URDF + sidecar, A3's axis turned from y to z
    let urdf = robots::AGILUS_URDF;
    let at = urdf.find("<joint name=\"a3\"").unwrap();
    let (head, tail) = urdf.split_at(at);
    let turned = format!(
        "{head}{}",
        tail.replacen("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 0 1\"/>", 1)
    );
    assert_ne!(turned, urdf, "the URDF edit took");
    std::fs::write(dir.join("turned.urdf"), turned).unwrap();
    // without its [opw] table: OPW's model is of the untouched arm (numeric IK instead)
    let sidecar = robots::AGILUS_SIDECAR;
    let (a, b) = (
        sidecar.find("[opw]").unwrap(),
        sidecar.find("[tool]").unwrap(),
    );
    std::fs::write(
        dir.join("turned.toml"),
        format!("{}{}", &sidecar[..a], &sidecar[b..]),
    )
    .unwrap();
    std::fs::write(
        dir.join("cell.toml"),
        "[robot]\nurdf = \"turned.urdf\"\nsidecar = \"turned.toml\"\n[discs]\ncount = 3\n",
    )
    .unwrap();
    for json in [false, true] {
        let mut args = vec!["plan", "--cell", "cell.toml", "-o", "out"];
        args.push(if json { "--json" } else { "-q" });
        let r = tamp(&args, dir);
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains("cannot write the KRL program")
                && stderr.contains("KUKA's Status and Turn need")
                && stderr.contains("A2 and A3"),
            "{stderr}"
        );
        // the robot's name, as its sidecar gives it
        let robot = robots::Robot::from_files(dir.join("turned.urdf"), dir.join("turned.toml"))
            .unwrap()
            .name;
        assert!(stderr.contains(&format!("robot `{robot}`")), "{stderr}");
        if json {
            let v: serde_json::Value =
                serde_json::from_slice(&r.stdout).expect("one JSON object on stdout");
            assert_eq!(v["kind"], "input", "{v}");
        }
        // nothing written: no output folder, no temporary beside it
        let left: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| !["cell.toml", "turned.urdf", "turned.toml"].contains(&n.as_str()))
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }
}
