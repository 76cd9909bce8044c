//! The top rule and the corners at the line tops: how the blended timing passes the top of a
//! line that meets a transfer ([`TopCorner`], [`corner_at`]).

use kinematics::Joints;
use nalgebra::Vector3;
use robots::Robot;

use crate::cell::Cell;

/// How the blended timing passes the top of a line that meets a transfer: the transfer begins
/// before the line ends, the two motions overlapping as one section
/// ([`motion::timing::corner_overlap`]), as long as the TCP keeps within `lateral` of the
/// line's vertical while it is more than `drop` below the top. At the top the carried disc's
/// bottom clears every bar top and stack top by the cell's `approach_height`; with `drop` half
/// of it the disc is still that far above them wherever it leaves the vertical line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TopCorner {
    /// How far below the top \[m\] the TCP may leave the vertical line.
    pub(crate) drop: f64,
    /// How far \[m\] from the vertical line the TCP may be further down.
    pub(crate) lateral: f64,
    /// The drop of raised lines, if [`super::timing::time_piece`] raises the lines of direct pieces first
    /// ([`super::raised`], [`TopCorner::raising`]).
    pub(crate) raise: Option<f64>,
}

/// Fraction of the cell's `approach_height` the TCP may be below a line top while it leaves
/// the vertical line ([`TopCorner::drop`]).
pub(crate) const TOP_CORNER_DROP: f64 = 0.5;

/// Horizontal distance \[m\] from the vertical line the TCP keeps further below the top
/// ([`TopCorner::lateral`]): the 0.1 mm of the line's own spline and as much again for the
/// transfer's start.
pub(crate) const TOP_CORNER_LATERAL: f64 = 5e-4;

impl TopCorner {
    /// The rule for `cell`'s line tops.
    pub(crate) fn for_cell(cell: &Cell) -> Self {
        Self {
            drop: TOP_CORNER_DROP * cell.motion.approach_height,
            lateral: TOP_CORNER_LATERAL,
            raise: None,
        }
    }

    /// The rule for `cell`'s raised tops ([`super::raised`]): the TCP may leave the vertical
    /// line where the carried disc's bottom is twice the cell's `clearances.carried` above the
    /// highest bar top or stack top (it is `approach_height` above them at the top), and never
    /// lower than [`TopCorner::for_cell`] allows. The empty gripper's finger tips are higher
    /// still (1 mm below the TCP, the disc's bottom half its thickness). Collisions are
    /// validated all the same.
    pub(crate) fn cleared(cell: &Cell) -> Self {
        let a = cell.motion.approach_height;
        let plain = Self::for_cell(cell);
        Self {
            drop: plain.drop.max(a - 2.0 * cell.clearances.carried),
            ..plain
        }
    }

    /// [`TopCorner::for_cell`] raising the lines of direct pieces first with the rule
    /// [`TopCorner::cleared`], as the optimised timing of a plan without motion in the loop.
    pub(crate) fn raising(cell: &Cell) -> Self {
        Self {
            raise: Some(Self::cleared(cell).drop),
            ..Self::for_cell(cell)
        }
    }

    /// Whether the TCP at `tcp` keeps the rule for the top at `top`.
    pub(crate) fn keeps(&self, top: &Vector3<f64>, tcp: &Vector3<f64>) -> bool {
        tcp.z >= top.z - self.drop || (tcp.x - top.x).hypot(tcp.y - top.y) <= self.lateral
    }
}

/// Horizontal distance \[m\] from a bar's axis within which the top rule is checked at a
/// piece's earlier raised tops ([`corner_at`]), as the optimised timing checks it.
pub(crate) const RULE_RADIUS: f64 = 0.05;

/// How many times slower the shorter section at a line top may run so that the two motions
/// overlap more (tried in order by [`super::timing::time_piece`]).
pub(crate) const CORNER_SLOW_DOWNS: [f64; 6] = [1.0, 1.005, 1.01, 1.02, 1.04, 1.08];

/// How section `s` of `traj` may begin before section `s − 1` ends at a line top at `top`
/// (the TCP there): the overlap \[s\], the section slowed down for it and by how much, when
/// that gains time. The jerks add where both motions use a joint, and a slightly slower
/// section leaves room for the other's: the factors of [`CORNER_SLOW_DOWNS`] are tried in
/// order until one gains no more than the best so far, on the shorter section. The overlap
/// never reaches back into an earlier overlap of section `s − 1`; it is at most half of each
/// section. With `raised` (the TCP at the piece's earlier tops: the raised tops of
/// [`super::raised`]) the overlap is at most [`super::raised::most_overlap`], which may reach
/// back into the earlier part (the next line begins before the last one ends, high above the
/// bars), the rule is kept at the earlier tops too (within [`RULE_RADIUS`] of their axes),
/// and either section may be the slowed one (the line's joints may be the ones at their
/// limits).
pub(crate) fn corner_at(
    robot: &Robot,
    options: &motion::timing::TimingOptions,
    rule: &TopCorner,
    top: &Vector3<f64>,
    traj: &motion::timing::Trajectory,
    s: usize,
    raised: Option<&[Vector3<f64>]>,
) -> Option<(f64, usize, f64)> {
    let (first, next) = (&traj.sections[s - 1], &traj.sections[s]);
    let earlier = match first.parts().split_last() {
        Some((_, before)) => before
            .iter()
            .map(|(begin, part)| begin + part.duration())
            .fold(0.0, f64::max),
        None => 0.0,
    };
    let own = first.duration() - earlier * first.time_scale();
    let most = (0.5 * next.duration()).min(match first.parts().last() {
        Some(_) => own,
        None => 0.5 * own,
    });
    let most = match raised {
        Some(_) => super::raised::most_overlap(robot, rule, top, (first, next), own),
        None => most,
    };
    let shorter = if first.duration() <= next.duration() {
        s - 1
    } else {
        s
    };
    let candidates: &[usize] = match raised {
        Some(_) => &[s - 1, s],
        None => &[shorter],
    };
    let pair = |slowed: usize, factor: f64| {
        let mut pair = [first.clone(), next.clone()];
        pair[slowed + 1 - s].slow_down(factor);
        pair
    };
    let earlier_tops = raised.unwrap_or(&[]);
    let mut keeps = |q: &Joints| {
        let tcp = robot.tcp_pose(q).translation.vector;
        rule.keeps(top, &tcp)
            && earlier_tops
                .iter()
                .all(|e| (tcp.x - e.x).hypot(tcp.y - e.y) >= RULE_RADIUS || rule.keeps(e, &tcp))
    };
    // (gain, overlap, factor, slowed), compared on the 1 ms grid; the best is confirmed
    let mut best: Option<(f64, f64, f64, usize)> = None;
    for &slowed in candidates {
        let short = traj.sections[slowed].duration();
        let mut own_best: Option<f64> = None;
        for &factor in &CORNER_SLOW_DOWNS {
            let [a, b] = pair(slowed, factor);
            let margin = options.limit_margin;
            let overlap = motion::timing::rough_corner_overlap(
                &a,
                &b,
                &robot.limits,
                margin,
                most,
                &mut keeps,
            );
            let gain = overlap - (factor - 1.0) * short;
            match own_best {
                Some(g) if gain <= g && g > 0.0 => break,
                Some(g) if gain <= g => {}
                _ => {
                    own_best = Some(gain);
                    if best.is_none_or(|b| gain > b.0) {
                        best = Some((gain, overlap, factor, slowed));
                    }
                }
            }
        }
    }
    let (_, rough, factor, slowed) = best.filter(|b| b.0 > 0.0)?;
    let short = traj.sections[slowed].duration();
    let [a, b] = pair(slowed, factor);
    let overlap = motion::timing::confirm_corner_overlap(
        &a,
        &b,
        &robot.limits,
        options.limit_margin,
        rough,
        &mut keeps,
    );
    (overlap - (factor - 1.0) * short > 0.0).then_some((overlap, slowed, factor))
}
