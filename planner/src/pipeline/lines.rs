//! The lines stage: the vertical straight lines of approach and retreat, walked by IK, and
//! their waypoints.

use kinematics::Joints;

/// Largest step of any joint between two IK points of a straight line \[rad\]; more is a change
/// of configuration.
pub(crate) const MAX_LINE_JUMP: f64 = 0.1;

/// How far \[rad\] (per joint) the joint-space chord between two waypoints of a line may pass
/// from the IK points of the line between them (about 0.1 mm at the TCP).
pub(crate) const LINE_CHORD_TOLERANCE: f64 = 2e-4;

/// The waypoints of a straight line from its IK points at equal steps (`walked`, the start
/// first): the fewest, greedily, such that every chord between consecutive waypoints passes
/// each IK point it spans within [`LINE_CHORD_TOLERANCE`] at the same fraction of the way.
/// Returns the waypoints after the start; the last is the end of the line. A line that one
/// chord follows is one straight segment, which the timing layer gives a jerk-limited
/// S-curve.
pub(crate) fn line_waypoints(walked: &[Joints]) -> Vec<Joints> {
    let mut out = Vec::new();
    let Some(&end) = walked.last() else {
        return out;
    };
    let mut from = 0;
    let spans = |a: usize, b: usize| {
        (a + 1..b).all(|m| {
            let f = (m - a) as f64 / (b - a) as f64;
            (0..6).all(|j| {
                let chord = walked[a][j] + f * (walked[b][j] - walked[a][j]);
                (walked[m][j] - chord).abs() <= LINE_CHORD_TOLERANCE
            })
        })
    };
    for k in 2..walked.len() {
        if !spans(from, k) {
            from = k - 1;
            out.push(walked[from]);
        }
    }
    if walked.len() > 1 {
        out.push(end);
    }
    out
}
