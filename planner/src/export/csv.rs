//! `trajectory.csv`: one row per sample, for streaming (e.g. over RSI at the sample period):
//! time, positions, velocities, accelerations, jerks (URDF joint values: rad, rad/s, rad/s²,
//! rad/s³) and the gripper state (1 = closed on a disc).

use std::fmt::Write;

use super::{EventKind, PlanOutput};

/// The text of `trajectory.csv`.
pub fn render(plan: &PlanOutput) -> String {
    let names = &plan.joint_names;
    let mut out = String::with_capacity(160 * plan.points.len() + 200);
    out.push_str("time");
    for prefix in ["pos", "vel", "acc", "jrk"] {
        for n in names {
            out.push(',');
            out.push_str(prefix);
            out.push('_');
            out.push_str(n);
        }
    }
    out.push_str(",gripper_closed\n");
    let mut events = plan.events.iter().peekable();
    let mut closed = false;
    for p in &plan.points {
        while let Some(e) = events.next_if(|e| e.time <= p.time + 1e-12) {
            closed = e.kind == EventKind::Pick;
        }
        // (written in place: no string per value; a value that rounds to −0 is written 0)
        let _ = write!(out, "{:.6}", p.time);
        for values in [&p.positions, &p.velocities, &p.accelerations, &p.jerks] {
            for v in values {
                let at = out.len();
                let _ = write!(out, ",{:.9}", v);
                if &out[at..] == ",-0.000000000" {
                    out.replace_range(at..at + 2, ",");
                }
            }
        }
        out.push_str(if closed { ",1\n" } else { ",0\n" });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::tests::sample_plan;

    #[test]
    fn one_row_per_sample_with_gripper_state() {
        let plan = sample_plan();
        let text = render(&plan);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), plan.points.len() + 1);
        assert!(lines[0].starts_with("time,pos_a1,"));
        assert_eq!(lines[0].split(',').count(), 1 + 24 + 1);
        assert!(lines[1].starts_with("0.000000,0.000000000,-1.500000000,"));
        // pick at 0.2 s, place at 0.8 s
        assert!(lines[2].ends_with(",0") && lines[3].ends_with(",1"));
        assert!(lines[8].ends_with(",1") && lines[9].ends_with(",0"));
    }
}
