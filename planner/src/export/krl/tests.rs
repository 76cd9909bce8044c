//! The KRL exporter on real plans: read back, modelled, checked.

use super::program::{Step, Target};
use super::*;
use crate::cell::Cell;
use crate::pipeline::{plan, robot_for, PlanOptions};

fn planned(cell: &Cell) -> PlanOutput {
    plan(cell, &PlanOptions::default()).unwrap().output
}

fn file<'a>(k: &'a KrlProgram, name: &str) -> &'a str {
    &k.files.iter().find(|(n, _)| n == name).unwrap().1
}

/// Checks what the tests of every cell check: the text reads back, the model's motion is
/// free (the check passes), every line stays on its vertical, the modules and names keep
/// their limits, and the lines end where the plan's do.
pub(crate) fn assert_sound(out: &PlanOutput, k: &KrlProgram) {
    let cell = &out.cell;
    let read = reader::read(&k.files, &cell.krl.name).unwrap();
    let robot = robot_for(cell).unwrap();
    let report = check::check(&read, &robot, cell, check::Scope::All).unwrap();
    assert!(report.failed.is_empty(), "{:?}", report.failed);
    assert!(
        report.max_line_deviation <= 1e-4,
        "{}",
        report.max_line_deviation
    );
    assert!(report.least_clearance > 0.0);
    for (name, steps) in &read.modules {
        assert!(name.len() <= settings::MAX_NAME, "{name}");
        let motions = steps
            .iter()
            .filter(|s| matches!(s, Step::Move { .. }))
            .count();
        assert!(motions <= cell.krl.max_motion_lines, "{name}: {motions}");
    }
    // every LIN target is a TCP pose of the plan's steps, within the written precision
    let targets: Vec<_> = out
        .krl
        .iter()
        .filter_map(|s| match s {
            KrlStep::Ptp { target, .. } => Some(robot.tcp_pose(target).translation.vector),
            _ => None,
        })
        .collect();
    let lins: Vec<_> = read
        .steps()
        .filter_map(|s| match s {
            Step::Move {
                target: Target::Pos { frame, .. },
                ..
            } => Some(Vector3::from(frame.xyz) * 1e-3),
            _ => None,
        })
        .collect();
    // every line is a LIN or a chain of PTP segments (each ending where the next begins)
    let mut runs = 0;
    let mut in_run = false;
    for s in read.steps() {
        let on_line = matches!(s, Step::Move { on_line: true, .. });
        if on_line && !in_run {
            runs += 1;
        }
        in_run = on_line;
    }
    assert_eq!(runs, k.summary.lines_as_ptp);
    assert_eq!(lins.len() + runs, 4 * out.summary.moves);
    for p in &lins {
        assert!(targets.iter().any(|t| (t - p).norm() < 1e-6), "{p}");
    }
}

#[test]
fn default_cell_program_reads_back_and_its_motion_is_checked_free() {
    let out = planned(&Cell::default());
    let k = from_plan(&out).unwrap();
    assert_sound(&out, &k);
    let s = &k.summary;
    assert_eq!((s.name.as_str(), s.modules), ("HANOI", 1));
    assert_eq!(s.motions, out.summary.waypoints);
    assert!(s.corners_approximated > 0);
    let src = file(&k, "HANOI.src");
    assert!(src.contains("\nBAS(#INITMOV, 0)\n") && src.contains("\nPTP XHOME\n"));
    assert!(src.contains("\nHANOI_M01( )\nEND\n"), "{src}");
    assert!(src.contains(&format!(
        "{} corners approximated (checked)",
        s.corners_approximated
    )));
    let m = file(&k, "HANOI_M01.src");
    assert_eq!(m.matches("\nLIN XP").count(), 4 * out.summary.moves);
    assert_eq!(m.matches("$OUT[1] = TRUE").count(), out.summary.moves);
    assert_eq!(
        m.matches(" C_DIS\n").count() + m.matches(" C_PTP\n").count(),
        s.corners_approximated
    );
    // same plan, same bytes
    assert_eq!(from_plan(&out).unwrap(), k);
}

#[test]
fn an_unsafe_approximation_is_caught_and_falls_back() {
    let out = planned(&Cell::default());
    let safe = from_plan(&out).unwrap();
    // the same text with every C_DIS at 100 mm: the blend may begin halfway down a retreat,
    // the ring still on its bar
    let unsafe_files: Vec<(String, String)> = safe
        .files
        .iter()
        .map(|(n, t)| {
            (
                n.clone(),
                t.replace("$APO.CDIS = 5.00", "$APO.CDIS = 100.00"),
            )
        })
        .collect();
    assert_ne!(unsafe_files, safe.files);
    let robot = robot_for(&out.cell).unwrap();
    let read = reader::read(&unsafe_files, "HANOI").unwrap();
    let report = check::check(&read, &robot, &out.cell, check::Scope::All).unwrap();
    assert!(!report.failed.is_empty(), "CDIS 100 mm passed the check");
    // asked for it, the exporter reduces those corners until they pass
    let mut cell = out.cell.clone();
    cell.krl.cdis = 0.1;
    let mut asked = out.clone();
    asked.cell = cell;
    let k = from_plan(&asked).unwrap();
    assert!(k.summary.corners_reduced > 0, "{:?}", k.summary);
    let read = reader::read(&k.files, "HANOI").unwrap();
    let dis: Vec<f64> = read
        .steps()
        .filter_map(|s| match s {
            Step::Move {
                approx: program::Approx::Dis(d),
                ..
            } => Some(*d),
            _ => None,
        })
        .collect();
    let wide = dis.iter().filter(|d| **d == 100.0).count();
    let lines = 2 * out.summary.moves;
    // fewer corners at the 100 mm asked for than lines that could take them
    assert!(
        wide < lines && wide + k.summary.corners_reduced >= dis.len(),
        "{dis:?}"
    );
    assert_sound(&asked, &k);
}

#[test]
fn a_line_the_controller_cannot_run_as_lin_is_written_as_checked_ptp_segments() {
    let out = planned(&Cell::default());
    // every line as PTP segments, as the exporter writes a line whose LIN would change the
    // configuration
    let k = build(&out, true).unwrap();
    assert_eq!(k.summary.lines_as_ptp, 4 * out.summary.moves);
    assert_sound(&out, &k);
    assert!(k.summary.max_line_deviation <= 1e-4, "{:?}", k.summary);
    let m = file(&k, "HANOI_M01.src");
    assert!(!m.contains("\nLIN "), "{m}");
    let segments = m.matches("\nPTP XL").count();
    assert!(segments >= 4 * out.summary.moves, "{segments}");
    let main = file(&k, "HANOI.src");
    assert!(
        main.contains(&format!(
            "{} vertical lines as PTP segments",
            4 * out.summary.moves
        )),
        "{main}"
    );
    // a segment point moved 1 mm off the vertical is seen
    let dat = file(&k, "HANOI_M01.dat");
    let line = dat.lines().find(|l| l.contains("E6AXIS XL")).unwrap();
    let a1 = line.split("A1 ").nth(1).unwrap().split(',').next().unwrap();
    let moved = line.replacen(
        &format!("A1 {a1},"),
        &format!("A1 {:.4},", a1.parse::<f64>().unwrap() + 0.2),
        1,
    );
    let files: Vec<_> = k
        .files
        .iter()
        .map(|(n, t)| (n.clone(), t.replace(line, &moved)))
        .collect();
    let robot = robot_for(&out.cell).unwrap();
    let read = reader::read(&files, "HANOI").unwrap();
    match check::check(&read, &robot, &out.cell, check::Scope::All) {
        Ok(r) => assert!(r.max_line_deviation > 5e-4, "{}", r.max_line_deviation),
        Err(e) => eprintln!("refused: {e}"),
    }
    // and a segment written approximated or as a LIN is refused by the reader
    let seg = m.lines().find(|l| l.starts_with("PTP XL")).unwrap();
    let files: Vec<_> = k
        .files
        .iter()
        .map(|(n, t)| (n.clone(), t.replacen(seg, &format!("{seg} C_PTP"), 1)))
        .collect();
    assert!(reader::read(&files, "HANOI").is_err());
}

#[test]
fn a_formatting_slip_in_the_text_is_caught() {
    let out = planned(&Cell::default());
    let k = from_plan(&out).unwrap();
    let robot = robot_for(&out.cell).unwrap();
    // a LIN target 1 mm off its vertical
    let dat = file(&k, "HANOI_M01.dat");
    let line = dat.lines().find(|l| l.contains("E6POS XP3=")).unwrap();
    let moved = line.replace("Y -200.0000", "Y -199.0000");
    assert_ne!(moved, line);
    let files: Vec<_> = k
        .files
        .iter()
        .map(|(n, t)| (n.clone(), t.replace(line, &moved)))
        .collect();
    let read = reader::read(&files, "HANOI").unwrap();
    match check::check(&read, &robot, &out.cell, check::Scope::All) {
        Ok(r) => assert!(r.max_line_deviation > 9e-4, "{}", r.max_line_deviation),
        Err(e) => eprintln!("refused: {e}"),
    }
    // statements the reader does not know are refused with their line
    for (from, to) in [
        ("LIN XP3\n", "LIN XP3 C_PTP\n"),
        ("LIN XP3\n", "  LIN XP999\n"),
        ("LIN XP3\n", "LIN XP3\nPTP {A1 90}\n"),
        ("$VEL.CP = 0.2500\n", "$VEL.CP = fast\n"),
    ] {
        let files: Vec<_> = k
            .files
            .iter()
            .map(|(n, t)| (n.clone(), t.replacen(from, to, 1)))
            .collect();
        let e = reader::read(&files, "HANOI").unwrap_err();
        assert_eq!(e.file, "HANOI_M01.src", "{e}");
        assert!(e.line > 3, "{e}");
    }
}

#[test]
fn modules_keep_the_line_limit_and_inputs_are_waited_for() {
    let mut cell = Cell::default();
    cell.krl.max_motion_lines = 10;
    cell.krl.closed_input = Some(3);
    cell.krl.name = "A_VERY_LONG_PROGRAM_NAME".into();
    cell.krl.home = Some(crate::pipeline::HOME);
    let out = planned(&cell);
    let k = from_plan(&out).unwrap();
    assert_sound(&out, &k);
    assert!(k.summary.modules >= 5, "{:?}", k.summary);
    let main = file(&k, "A_VERY_LONG_PROGRAM_NAME.src");
    assert!(main.contains("\nA_VERY_LONG_PROGRAM__M01( )\n"), "{main}");
    let m = file(&k, "A_VERY_LONG_PROGRAM__M01.src");
    assert!(m.contains("WAIT FOR $IN[3] OR $TIMER_FLAG[1]") && m.contains("HALT"));
    assert!(m.contains("$OUT[1] = FALSE\nWAIT SEC 0.300"));
    let dat = file(&k, "A_VERY_LONG_PROGRAM_NAME.dat");
    assert!(dat.contains("XHOME={A1 0.0000,A2 -90.0000,A3 90.0000,A4 0.0000,A5 90.0000,"));
}

#[test]
fn names_that_would_reach_the_program_are_refused_with_their_field() {
    let mut cell = Cell::default();
    cell.speed_zones.push(crate::cell::SpeedZoneSpec {
        name: "window\nPTP {A1 90}".into(),
        center: [0.6, 0.0, 0.2],
        size: [0.1, 0.1, 0.1],
        max_speed: 0.1,
    });
    let e = cell.validate().unwrap_err().to_string();
    assert!(e.contains("speed_zones[0].name"), "{e}");
    cell.speed_zones[0].name = "w".repeat(41);
    assert!(cell.validate().is_err());
    cell.speed_zones[0].name = "fenêtre".into();
    assert!(cell.validate().is_err());
    cell.speed_zones[0].name = "window 1".into();
    cell.validate().unwrap();
    for bad in ["", "1ABC", "A-B", "END", &"A".repeat(25)] {
        let mut c = Cell::default();
        c.krl.name = bad.into();
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("krl.name"), "{bad}: {e}");
    }
    // a very long name or comment is echoed cut, not whole
    let mut c = Cell::default();
    c.krl.name = "A".repeat(1_000_000);
    let e = c.validate().unwrap_err().to_string();
    assert!(e.starts_with("krl.name") && e.len() < 400, "{}", e.len());
    assert!(e.contains("999920 more characters"), "{e}");
    let mut c = Cell::default();
    c.krl.name = "A".repeat(24);
    c.validate().unwrap();
}

#[test]
fn the_default_payload_is_the_gripper_and_the_heaviest_disc() {
    let cell = Cell::default();
    let k = &cell.krl;
    let p = k.payload(&cell, 0.12);
    let d = cell.disc_diameters().iter().copied().fold(0.0, f64::max) / 2.0;
    let h = cell.hole_diameter() / 2.0;
    let disc = k.disc_density * std::f64::consts::PI * (d * d - h * h) * cell.discs.thickness;
    assert!((p.mass - k.gripper_mass - disc).abs() < 1e-12);
    assert!(p.center_of_mass[2] > 0.06 && p.center_of_mass[2] < 0.12);
}

#[test]
fn a_module_read_again_reuses_its_reading_only_when_its_text_is_the_same() {
    let out = planned(&Cell::default());
    let k = from_plan(&out).unwrap();
    let read = reader::read(&k.files, "HANOI").unwrap();
    // a reading that is not the text's: reused where the text is the one it stands for
    let mut other = read.clone();
    other.modules[0].1.truncate(1);
    let again = reader::read_reusing(&k.files, "HANOI", Some((&k.files, &other))).unwrap();
    assert_eq!(again, other);
    assert_ne!(again, read);
    // one point of the module's data list moved: read from its text, as without a reading
    // before
    let dat = file(&k, "HANOI_M01.dat");
    let line = dat.lines().find(|l| l.contains("E6POS XP3=")).unwrap();
    let moved = line.replace("Y -200.0000", "Y -199.0000");
    let slip: Vec<_> = k
        .files
        .iter()
        .map(|(n, t)| (n.clone(), t.replace(line, &moved)))
        .collect();
    assert_ne!(slip, k.files);
    let fresh = reader::read(&slip, "HANOI").unwrap();
    assert_ne!(fresh, read);
    let reused = reader::read_reusing(&slip, "HANOI", Some((&k.files, &other))).unwrap();
    assert_eq!(reused, fresh);
    // and a statement the reader does not know is refused as without it
    let bad: Vec<_> = k
        .files
        .iter()
        .map(|(n, t)| (n.clone(), t.replacen("LIN XP3\n", "LIN XP3 C_PTP\n", 1)))
        .collect();
    let e = reader::read_reusing(&bad, "HANOI", Some((&k.files, &read))).unwrap_err();
    assert_eq!(e, reader::read(&bad, "HANOI").unwrap_err());
}
