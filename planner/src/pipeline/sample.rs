//! Sampling the segments on the output grid (lines by IK with finite differences).

use kinematics::Joints;
use nalgebra::{Isometry3, Translation3};
use robots::Robot;

use super::segments::Segment;
use crate::export::Sample;

pub(crate) fn joint_gap(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|j| (a[j] - b[j]).abs()).fold(0.0, f64::max)
}

/// A sample at rest at `q` (the time is set by the caller).
pub(crate) fn rest(q: &Joints) -> Sample {
    Sample {
        time: 0.0,
        positions: *q,
        velocities: [0.0; 6],
        accelerations: [0.0; 6],
        jerks: [0.0; 6],
    }
}

/// Evaluates the segments at `t` within segment `seg` (local time `tau`).
pub(crate) fn evaluate(robot: &Robot, seg: &Segment, tau: f64, near: &Joints) -> Sample {
    match seg {
        Segment::Joint {
            q0,
            q1,
            profile,
            capped,
        } => {
            let (s, sd, sdd, sddd) = match capped {
                Some(c) => c.at(tau),
                None => profile.at(tau),
            };
            let mut p = rest(q0);
            for i in 0..6 {
                let d = q1[i] - q0[i];
                p.positions[i] = q0[i] + d * s;
                p.velocities[i] = d * sd;
                p.accelerations[i] = d * sdd;
                p.jerks[i] = d * sddd;
            }
            p
        }
        Segment::Line {
            from,
            direction,
            profile,
            ..
        } => {
            // positions by IK on the line; derivatives by the chain rule over the path
            // parameter s [m] (d1, d2, d3 = first to third derivative of q in s, by central
            // differences of the IK): q̇ = d1 ṡ, q̈ = d2 ṡ² + d1 s̈,
            // jerk = d3 ṡ³ + 3 d2 ṡ s̈ + d1 (d s̈/dt); exact rest at the ends
            let at = |s: f64, near: &Joints| -> Joints {
                let pose = Isometry3::from_parts(
                    Translation3::from(from.translation.vector + direction * s),
                    from.rotation,
                );
                robot
                    .inverse_near(&pose, near)
                    .solutions
                    .first()
                    .map(|s| s.joints)
                    .unwrap_or(*near)
            };
            let (s, sd, sdd, sddd) = profile.at(tau);
            let q = at(s, near);
            let h = 5e-4;
            let qp = at(s + h, &q);
            let qm = at(s - h, &q);
            let qpp = at(s + 2.0 * h, &qp);
            let qmm = at(s - 2.0 * h, &qm);
            let mut p = rest(&q);
            for i in 0..6 {
                let d1 = (qp[i] - qm[i]) / (2.0 * h);
                let d2 = (qp[i] - 2.0 * q[i] + qm[i]) / (h * h);
                let d3 = (qpp[i] - 2.0 * qp[i] + 2.0 * qm[i] - qmm[i]) / (2.0 * h * h * h);
                p.velocities[i] = d1 * sd;
                p.accelerations[i] = d2 * sd * sd + d1 * sdd;
                p.jerks[i] = d3 * sd * sd * sd + 3.0 * d2 * sd * sdd + d1 * sddd;
            }
            p
        }
        Segment::Dwell { q, .. } => rest(q),
    }
}

pub(crate) fn sample(robot: &Robot, segments: &[Segment], period: f64) -> Vec<Sample> {
    let total: f64 = segments.iter().map(Segment::duration).sum();
    let count = (total / period).floor() as usize;
    let mut times: Vec<f64> = (0..=count).map(|k| k as f64 * period).collect();
    if total - count as f64 * period > 1e-6 {
        times.push(total);
    }
    let mut out = Vec::with_capacity(times.len());
    let (mut seg, mut start) = (0, 0.0);
    let mut near = segments.first().map(Segment::end).unwrap_or([0.0; 6]);
    if let Some(Segment::Joint { q0, .. } | Segment::Line { q0, .. }) = segments.first() {
        near = *q0;
    }
    for t in times {
        while seg + 1 < segments.len() && t > start + segments[seg].duration() + 1e-12 {
            start += segments[seg].duration();
            seg += 1;
        }
        let mut p = evaluate(robot, &segments[seg], t - start, &near);
        p.time = t;
        near = p.positions;
        out.push(p);
    }
    out
}
