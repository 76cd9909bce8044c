//! Property tests: parse ∘ write of the plan's output formats is the identity, to the precision
//! each writes. `trajectory.json` read back (as `tamp report` reads it) gives every number
//! exactly as rounded to 1e-9, and writing what was read gives the same bytes; `trajectory.csv`
//! read back gives every value within half its last digit and the gripper state of the events.

use proptest::prelude::*;

use super::tests::sample_plan;
use super::{csv, json, round9, EventKind, PlanOutput, Sample};
use crate::report::TrajectoryFile;

/// Random samples: times increasing from 0, joint values over a wide range with some of
/// exactly 0, −0 and values that round to ±0 at 1e-9.
fn points() -> impl Strategy<Value = Vec<Sample>> {
    let value = prop_oneof![
        8 => -100.0f64..100.0,
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => -4e-10f64..4e-10,
        1 => -1e4f64..1e4,
    ];
    let row = prop::collection::vec(value, 24);
    prop::collection::vec((1e-4f64..1.0, row), 1..40).prop_map(|rows| {
        let mut t = 0.0;
        rows.into_iter()
            .enumerate()
            .map(|(i, (dt, v))| {
                if i > 0 {
                    t += dt;
                }
                let six = |k: usize| std::array::from_fn(|j| v[6 * k + j]);
                Sample {
                    time: t,
                    positions: six(0),
                    velocities: six(1),
                    accelerations: six(2),
                    jerks: six(3),
                }
            })
            .collect()
    })
}

/// The sample plan with `points`, its pick and place moved to fractions of the duration.
fn plan_with(points: Vec<Sample>, pick: f64, place: f64) -> PlanOutput {
    let mut plan = sample_plan();
    let end = points.last().map_or(0.0, |p| p.time);
    plan.points = points;
    plan.events[0].time = pick * end;
    plan.events[1].time = (pick + place * (1.0 - pick)) * end;
    plan
}

fn rows(p: &Sample) -> [&[f64; 6]; 4] {
    [&p.positions, &p.velocities, &p.accelerations, &p.jerks]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn trajectory_json_reads_back_as_written(
        points in points(),
        pick in 0.0f64..1.0,
        place in 0.0f64..1.0,
    ) {
        let plan = plan_with(points, pick, place);
        let text = json::render(&plan);
        let file: TrajectoryFile = serde_json::from_str(&text).expect("trajectory.json parses");
        prop_assert_eq!(&file.joint_names, &plan.joint_names);
        prop_assert!(file.points.jerks_reported, "jerks written");
        let read_back = &file.points.samples;
        prop_assert_eq!(read_back.len(), plan.points.len());
        for (read, written) in read_back.iter().zip(&plan.points) {
            prop_assert_eq!(read.time.to_bits(), round9(written.time).to_bits());
            for (r, w) in rows(read).iter().zip(rows(written)) {
                for j in 0..6 {
                    // bit for bit: no −0, no digit lost
                    prop_assert_eq!(r[j].to_bits(), round9(w[j]).to_bits(), "{} vs {}", r[j], w[j]);
                }
            }
        }
        prop_assert_eq!(file.events.len(), plan.events.len());
        prop_assert_eq!(&file.cell, &plan.cell);
        // written again from what was read: the same bytes
        let mut again = plan.clone();
        again.points.clone_from(read_back);
        prop_assert_eq!(json::render(&again), text);
    }

    #[test]
    fn trajectory_csv_reads_back_within_its_digits(
        points in points(),
        pick in 0.0f64..1.0,
        place in 0.0f64..1.0,
    ) {
        let plan = plan_with(points, pick, place);
        let text = csv::render(&plan);
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
        prop_assert_eq!(header.len(), 26);
        let mut n = 0;
        for (line, p) in lines.zip(&plan.points) {
            n += 1;
            let fields: Vec<&str> = line.split(',').collect();
            prop_assert_eq!(fields.len(), 26, "{}", line);
            let t: f64 = fields[0].parse().expect("a time");
            prop_assert!((t - p.time).abs() <= 5.000001e-7, "time {} vs {}", t, p.time);
            for (k, row) in rows(p).iter().enumerate() {
                for j in 0..6 {
                    let text = fields[1 + 6 * k + j];
                    let v: f64 = text.parse().expect("a number");
                    prop_assert!((v - row[j]).abs() <= 5.000001e-10 * row[j].abs().max(1.0),
                        "{} vs {}", v, row[j]);
                    prop_assert!(text != "-0.000000000", "a negative zero in {}", line);
                }
            }
            let closed = plan
                .events
                .iter()
                .rfind(|e| e.time <= p.time + 1e-12)
                .is_some_and(|e| e.kind == EventKind::Pick);
            prop_assert_eq!(fields[25], if closed { "1" } else { "0" });
        }
        prop_assert_eq!(n, plan.points.len());
    }
}
