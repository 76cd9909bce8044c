//! Random layouts never make `tamp plan` or `tamp reach` panic: each ends in a validated plan
//! or in an error that names what is wrong, in every timing and motion-in-the-loop mode.

use std::panic::{catch_unwind, AssertUnwindSafe};

use planner::cell::{Cell, Fixture, SpeedZoneSpec};
use planner::feasibility::{Feasibility, TaskCosts};
use planner::pipeline::{plan, robot_for, PlanOptions, TimingMode};
use planner::reach::{check_layout, ReachOptions};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A layout near the default one, often broken: bars moved (overlapping, off the table, out of
/// reach), a box dropped somewhere, a speed zone, other disc sizes and approach heights.
fn random_cell(rng: &mut ChaCha8Rng) -> Cell {
    let mut cell = Cell::default().with_discs(rng.gen_range(1..=3));
    for bar in &mut cell.bars {
        if rng.gen_bool(0.08) {
            // anywhere, off the table or out of reach too
            bar.position[0] += rng.gen_range(-0.35..0.6);
            bar.position[1] += rng.gen_range(-0.3..0.3);
        } else if rng.gen_bool(0.6) {
            // on the table
            bar.position[0] = (bar.position[0] + rng.gen_range(-0.15..0.25)).clamp(0.32, 0.78);
            bar.position[1] = (bar.position[1] + rng.gen_range(-0.12..0.12)).clamp(-0.38, 0.38);
        }
    }
    if rng.gen_bool(0.3) {
        cell.obstacles.push(Fixture {
            name: "box".into(),
            center: [
                rng.gen_range(0.2..0.9),
                rng.gen_range(-0.4..0.4),
                rng.gen_range(0.0..0.4),
            ],
            size: [rng.gen_range(0.01..0.2); 3],
        });
    }
    if rng.gen_bool(0.3) {
        cell.speed_zones.push(SpeedZoneSpec {
            name: "zone".into(),
            center: [rng.gen_range(0.3..0.8), rng.gen_range(-0.3..0.3), 0.2],
            size: [rng.gen_range(0.05..0.4), rng.gen_range(0.05..0.4), 0.4],
            max_speed: rng.gen_range(0.05..1.0),
        });
    }
    if rng.gen_bool(0.2) {
        cell.discs.largest = rng.gen_range(0.05..0.12);
    }
    if rng.gen_bool(0.2) {
        cell.motion.approach_height = rng.gen_range(0.0..0.1);
    }
    cell
}

#[test]
fn random_layouts_plan_or_fail_with_a_reason_and_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let (mut planned, mut refused, mut lines_as_ptp) = (0, 0, 0);
    for case in 0..36 {
        let cell = random_cell(&mut rng);
        let options = PlanOptions {
            // (the product's default and blended by turns, without a draw of the layouts' stream)
            timing: if rng.gen_bool(0.25) {
                TimingMode::Stops
            } else if case % 2 == 0 {
                TimingMode::Optimised
            } else {
                TimingMode::Blended
            },
            feasibility: if rng.gen_bool(0.3) {
                Feasibility::Motion
            } else {
                Feasibility::Rules
            },
            task_costs: if rng.gen_bool(0.15) {
                TaskCosts::Time
            } else {
                TaskCosts::Moves
            },
            ..PlanOptions::default()
        };
        let outcome = catch_unwind(AssertUnwindSafe(|| plan(&cell, &options)))
            .unwrap_or_else(|_| panic!("case {case}: plan panicked on {cell:?} with {options:?}"));
        match outcome {
            Ok(p) => {
                planned += 1;
                let s = &p.output.summary;
                assert!(s.cycle_time > 0.0 && s.samples > 1, "case {case}");
                assert!(s.worst_limit_margin.margin >= -1e-6, "case {case}");
                for z in &s.speed_zones {
                    assert!(z.peak_speed <= z.max_speed * (1.0 + 1e-6), "case {case}");
                }
                // the KRL program: written, read back and its motion checked free, every
                // line on its vertical
                let krl = planner::export::krl::from_plan(&p.output)
                    .unwrap_or_else(|e| panic!("case {case}: {}", planner::error_chain(&e)));
                assert!(krl.summary.max_line_deviation <= 1e-4, "case {case}");
                assert!(krl.summary.least_clearance > 0.0, "case {case}");
                lines_as_ptp += krl.summary.lines_as_ptp;
            }
            Err(e) => {
                refused += 1;
                let text = planner::error_chain(&e);
                eprintln!("case {case}: {text}");
                assert!(text.len() > 20, "case {case}: a reason, not {text:?}");
            }
        }
        if let Ok(robot) = robot_for(&cell) {
            let report = catch_unwind(AssertUnwindSafe(|| {
                check_layout(&cell, &robot, &ReachOptions::default())
            }))
            .unwrap_or_else(|_| panic!("case {case}: reach panicked on {cell:?}"));
            assert!(
                report.workable || report.reason_text.is_some(),
                "case {case}"
            );
        }
    }
    eprintln!("{planned} planned, {refused} refused, {lines_as_ptp} KRL lines as PTP segments");
    // case 1's line crosses a change of configuration: written as PTP segments, checked
    assert!(
        lines_as_ptp >= 1,
        "no line needed PTP segments: the fallback is not exercised"
    );
    // both kinds occur, or the layouts were not random enough to mean anything
    assert!(
        planned >= 5 && refused >= 5,
        "{planned} planned, {refused} refused"
    );
}

/// Writes eight random layouts (seed 8) as JSON cells into the folder `TAMP_CELLS_DIR` names:
/// the cells `scripts/outputs_identical.sh` plans with two builds and compares.
#[test]
#[ignore = "a tool of scripts/outputs_identical.sh"]
fn write_eight_random_cells() {
    let dir = std::path::PathBuf::from(std::env::var("TAMP_CELLS_DIR").expect("TAMP_CELLS_DIR"));
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for case in 0..8 {
        let cell = random_cell(&mut rng);
        let text = serde_json::to_string_pretty(&cell).unwrap();
        std::fs::write(dir.join(format!("random_{case}.json")), text).unwrap();
    }
}

/// One random edit of a TOML value: a number replaced by an extreme or nearby one, a string by
/// an odd one, a key removed or a stray one added, an array grown or cut, a type changed.
fn mutate(value: &mut toml::Value, rng: &mut ChaCha8Rng) {
    use toml::Value;
    match value {
        Value::Table(t) if !t.is_empty() && rng.gen_bool(0.85) => {
            let keys: Vec<String> = t.keys().cloned().collect();
            let key = &keys[rng.gen_range(0..keys.len())];
            match rng.gen_range(0..20) {
                0 => {
                    t.remove(key);
                }
                1 => {
                    t.insert("stray".into(), Value::Integer(1));
                }
                _ => mutate(t.get_mut(key).unwrap(), rng),
            }
        }
        Value::Array(a) if !a.is_empty() && rng.gen_bool(0.8) => match rng.gen_range(0..10) {
            0 => {
                let first = a[0].clone();
                a.push(first);
            }
            1 => {
                a.pop();
            }
            _ => {
                let i = rng.gen_range(0..a.len());
                mutate(&mut a[i], rng);
            }
        },
        Value::Float(_) | Value::Integer(_) => {
            let old = match value {
                Value::Float(f) => *f,
                Value::Integer(i) => *i as f64,
                _ => 0.0,
            };
            let new = match rng.gen_range(0..12) {
                0 => 0.0,
                1 => -old,
                2 => 1e-9,
                3 => 1e308,
                4 => -1e308,
                5 => f64::NAN,
                6 => f64::INFINITY,
                7 => old * 1e6,
                8 => old * 1e-6,
                _ => old * rng.gen_range(0.5..1.5) + rng.gen_range(-0.05..0.05),
            };
            *value = if matches!(value, Value::Integer(_)) && rng.gen_bool(0.7) {
                Value::Integer(if new.is_finite() { new as i64 } else { -1 })
            } else {
                Value::Float(new)
            };
        }
        Value::String(s) => {
            *s = match rng.gen_range(0..4) {
                0 => String::new(),
                1 => "x".repeat(10_000),
                2 => format!("{s}{s}"),
                _ => "cube".into(),
            }
        }
        other => {
            *other = match rng.gen_range(0..3) {
                0 => Value::String("7".into()),
                1 => Value::Array(Vec::new()),
                _ => Value::Boolean(true),
            }
        }
    }
}

/// 1,600 mutations of `cells/default.toml` (one to three edits each) never panic: each is read
/// and checked as `tamp plan` reads it (parse, validate, the robot with its limits, the
/// collision world), and every refusal is a typed error of bad input that names what is wrong.
/// Every 10th valid cell is also checked by `tamp reach` (its poses, IK and collisions).
#[test]
fn a_thousand_mutated_default_cells_load_or_fail_typed_and_never_panic() {
    let text = include_str!("../cells/default.toml");
    let base: toml::Value = toml::from_str(text).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let (mut parse, mut invalid, mut valid, mut reached) = (0, 0, 0, 0);
    let mut unwritable = 0;
    for case in 0..1600 {
        let mut value = base.clone();
        for _ in 0..rng.gen_range(1..=3) {
            mutate(&mut value, &mut rng);
        }
        let Ok(mutated) = toml::to_string(&value) else {
            // no TOML text holds it (e.g. a list of tables turned into a list of numbers)
            unwritable += 1;
            continue;
        };
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            let cell = match Cell::from_toml_str(&mutated) {
                Ok(c) => c,
                Err(e) => return Err((0, e.to_string(), planner::failure::classify(&e).0)),
            };
            if let Err(e) = cell.validate() {
                let text = e.to_string();
                return Err((1, text, planner::failure::classify(&e).0));
            }
            let robot = robot_for(&cell).map_err(|e| {
                (
                    1,
                    planner::error_chain(&e),
                    planner::failure::classify(&e).0,
                )
            })?;
            planner::pipeline::collision_world(&cell, &robot).map_err(|e| {
                (
                    1,
                    planner::error_chain(&e),
                    planner::failure::classify(&e).0,
                )
            })?;
            Ok((cell, robot))
        }))
        .unwrap_or_else(|_| panic!("case {case}: panicked on\n{mutated}"));
        match outcome {
            Ok((cell, robot)) => {
                valid += 1;
                if valid % 10 == 1 {
                    reached += 1;
                    let report = catch_unwind(AssertUnwindSafe(|| {
                        check_layout(&cell, &robot, &ReachOptions::default())
                    }))
                    .unwrap_or_else(|_| panic!("case {case}: reach panicked on\n{mutated}"));
                    assert!(
                        report.workable || report.reason_text.is_some(),
                        "case {case}"
                    );
                }
            }
            Err((stage, message, kind)) => {
                if stage == 0 {
                    parse += 1;
                } else {
                    invalid += 1;
                    // what is wrong is named: a field of the file, a bar or a disc
                    let named = [
                        "robot",
                        "tool",
                        "table",
                        "bars",
                        "bar ",
                        "disc",
                        "motion",
                        "clearances",
                        "limits",
                        "obstacles",
                        "speed_zones",
                        "joint",
                        "krl",
                    ];
                    assert!(
                        named.iter().any(|n| message.contains(n)),
                        "case {case}: {message}\n{mutated}"
                    );
                }
                assert_eq!(
                    kind,
                    planner::failure::Kind::Input,
                    "case {case}: {message}"
                );
                assert!(
                    message.len() > 10 && message.len() < 2000,
                    "case {case}: {message}"
                );
            }
        }
    }
    eprintln!(
        "{parse} unreadable, {invalid} refused, {valid} valid ({reached} reach-checked), \
         {unwritable} not writable as TOML"
    );
    assert!(
        parse + invalid + valid >= 1000,
        "{parse} + {invalid} + {valid}"
    );
    assert!(
        parse >= 50 && invalid >= 200 && valid >= 100,
        "{parse} / {invalid} / {valid}"
    );
}
