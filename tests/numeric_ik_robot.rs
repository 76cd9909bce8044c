//! The built-in Agilus written out as URDF + sidecar without its `[opw]` table, so that its IK
//! is numeric: it plans the default cell as the built-in robot does (cycle time within 1 %, the
//! same KRL program: Status and Turn from the chain), and `tamp reach` agrees on a sweep.

use std::path::Path;
use std::process::{Command, Output};

fn tamp(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tamp"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run tamp")
}

/// Writes `agilus.urdf`, `agilus.toml` (no `[opw]`) and `cell.toml` with `discs` discs into `dir`.
fn write_numeric_agilus(dir: &Path, discs: usize) {
    let sidecar = robots::AGILUS_SIDECAR;
    let (a, b) = (
        sidecar.find("[opw]").unwrap(),
        sidecar.find("[tool]").unwrap(),
    );
    std::fs::write(dir.join("agilus.urdf"), robots::AGILUS_URDF).unwrap();
    std::fs::write(
        dir.join("agilus.toml"),
        format!("{}{}", &sidecar[..a], &sidecar[b..]),
    )
    .unwrap();
    std::fs::write(
        dir.join("cell.toml"),
        format!("[robot]\nurdf = \"agilus.urdf\"\nsidecar = \"agilus.toml\"\n[discs]\ncount = {discs}\n"),
    )
    .unwrap();
}

fn cycle_time(dir: &Path) -> f64 {
    let text = std::fs::read_to_string(dir.join("trajectory.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["summary"]["cycle_time"]
        .as_f64()
        .unwrap_or_else(|| panic!("no summary.cycle_time in {}", &text[..200.min(text.len())]))
}

#[test]
fn the_agilus_without_opw_plans_the_default_cell_as_the_built_in_one() {
    for discs in [3, 6] {
        let root = tempfile::tempdir().unwrap();
        write_numeric_agilus(root.path(), discs);
        let r = tamp(
            &["plan", "--cell", "cell.toml", "-q", "-o", "own"],
            root.path(),
        );
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let n = discs.to_string();
        let r = tamp(
            &["plan", "--discs", &n, "-q", "-o", "built_in"],
            root.path(),
        );
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let (own, built_in) = (
            cycle_time(&root.path().join("own")),
            cycle_time(&root.path().join("built_in")),
        );
        assert!(
            (own - built_in).abs() <= 0.01 * built_in,
            "n = {discs}: {own} s against {built_in} s"
        );
        // the same KRL program: Status and Turn from the chain are the analytic ones (the
        // least clearance's pair of bodies may differ at a tie)
        let krl = |dir: &str| {
            let mut files: Vec<(String, String)> = std::fs::read_dir(root.path().join(dir))
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|x| x == "src" || x == "dat"))
                .map(|p| {
                    let text = std::fs::read_to_string(&p).unwrap();
                    let kept: Vec<&str> = text
                        .lines()
                        // the planned cycle time is compared above (within 1 %)
                        .filter(|l| {
                            !l.starts_with("; Checked motion") && !l.contains("planned cycle")
                        })
                        .collect();
                    (
                        p.file_name().unwrap().to_string_lossy().into_owned(),
                        kept.join("\n"),
                    )
                })
                .collect();
            files.sort();
            files
        };
        let (a, b) = (krl("own"), krl("built_in"));
        assert!(a.len() >= 4, "{a:?}");
        for ((na, ta), (nb, tb)) in a.iter().zip(&b) {
            assert_eq!(na, nb);
            assert!(ta == tb, "n = {discs}: {na} differs:\n{ta}\n---\n{tb}");
        }
        assert_eq!(a.len(), b.len());
    }
}

#[test]
fn reach_agrees_on_a_sweep_with_numeric_ik() {
    let root = tempfile::tempdir().unwrap();
    write_numeric_agilus(root.path(), 3);
    let sweep = "x=0.3:1.2:0.15,y=-0.6:0.6:0.3";
    let own = tamp(
        &[
            "reach",
            "cell.toml",
            "--sweep",
            sweep,
            "--bar",
            "3",
            "--csv",
            "own.csv",
        ],
        root.path(),
    );
    assert!(
        own.status.success(),
        "{}",
        String::from_utf8_lossy(&own.stderr)
    );
    let built_in = tamp(
        &[
            "reach",
            "--sweep",
            sweep,
            "--bar",
            "3",
            "--csv",
            "built_in.csv",
        ],
        root.path(),
    );
    assert!(built_in.status.success());
    // x, y, workable and the limit margin agree at every point (the reason texts may differ in
    // the height of a grazing contact by a fraction of a millimetre).
    let columns = |f: &str| -> Vec<String> {
        std::fs::read_to_string(root.path().join(f))
            .unwrap()
            .lines()
            .map(|l| l.splitn(5, ',').take(4).collect::<Vec<_>>().join(","))
            .collect()
    };
    let (a, b) = (columns("own.csv"), columns("built_in.csv"));
    assert_eq!(a.len(), 1 + 7 * 5);
    assert_eq!(a, b);
    assert!(
        a.iter().skip(1).any(|l| l.split(',').nth(2) == Some("1")),
        "{a:?}"
    );
}
