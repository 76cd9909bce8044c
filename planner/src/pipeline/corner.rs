//! The top rule and the corners at the line tops: how the blended timing passes the top of a
//! line that meets a transfer ([`TopCorner`], [`corner_at`]).

use kinematics::{JointKind, Joints};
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

    /// The rule of the raised tops where this one raises the lines of direct pieces first
    /// ([`TopCorner::raising`]: then [`TopCorner::cleared`]).
    pub(crate) fn raised_rule(&self) -> Option<Self> {
        Some(Self {
            drop: self.raise?,
            raise: None,
            ..*self
        })
    }

    /// This rule without raising the lines first ([`TopCorner::raising`]'s
    /// [`TopCorner::for_cell`]).
    pub(crate) fn unraised(&self) -> Self {
        Self {
            raise: None,
            ..*self
        }
    }

    /// Whether the TCP at `tcp` keeps the rule for the top at `top`.
    pub(crate) fn keeps(&self, top: &Vector3<f64>, tcp: &Vector3<f64>) -> bool {
        tcp.z >= top.z - self.drop || (tcp.x - top.x).hypot(tcp.y - top.y) <= self.lateral
    }

    /// Whether every TCP within `moved` \[m\] of `tcp` is no lower than the drop below `top`
    /// (`Some(true)`), or none is (`Some(false)`); `None` where that differs.
    pub(crate) fn high_within(
        &self,
        top: &Vector3<f64>,
        tcp: &Vector3<f64>,
        moved: f64,
    ) -> Option<bool> {
        within(tcp.z - (top.z - self.drop), moved)
    }

    /// Whether every TCP within `moved` \[m\] of `tcp` is within the lateral distance of the
    /// vertical through `top` (`Some(true)`), or none is (`Some(false)`); `None` where that
    /// differs.
    pub(crate) fn near_within(
        &self,
        top: &Vector3<f64>,
        tcp: &Vector3<f64>,
        moved: f64,
    ) -> Option<bool> {
        within(self.lateral - horizontal(tcp, top), moved)
    }
}

/// The horizontal distance \[m\] from `a` to `b`, within rounding of `hypot` (far less than
/// [`RULE_CHECK_SLACK`]).
fn horizontal(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let (dx, dy) = (a.x - b.x, a.y - b.y);
    (dx * dx + dy * dy).sqrt()
}

/// Whether `excess` \[m\] is at least 0 wherever it may be up to `moved` less or more:
/// `Some(true)`, `Some(false)` where it is below 0 for all, else `None`.
fn within(excess: f64, moved: f64) -> Option<bool> {
    if excess >= moved {
        Some(true)
    } else if excess < -moved {
        Some(false)
    } else {
        None
    }
}

/// For each axis of `robot` the length of the chain from it to the TCP
/// ([`Robot::axis_reach`]), the most the TCP moves per radian of the axis; `None` for a
/// chain with a prismatic joint.
pub(crate) fn tcp_reach(robot: &Robot) -> Option<Joints> {
    let revolute = robot
        .chain
        .joints()
        .iter()
        .all(|j| j.kind != JointKind::Prismatic);
    revolute.then(|| robot.axis_reach(&robot.tool.tcp))
}

/// The most \[m\] the TCP moves from `a` to `b` (along the joint-linear motion, so between
/// any two positions), `reach` from [`tcp_reach`], with [`RULE_CHECK_SLACK`].
pub(crate) fn tcp_moved(reach: &Joints, a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|j| (b[j] - a[j]).abs() * reach[j]).sum::<f64>() + RULE_CHECK_SLACK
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
    let mut check = RuleCheck::new(robot, rule, top, raised.unwrap_or(&[]));
    let mut keeps = |q: &Joints| check.keeps(q);
    // (gain, overlap, factor, slowed), compared on the 1 ms grid; the best is confirmed
    let mut best: Option<(f64, f64, f64, usize)> = None;
    // the overlap of the pair as it is (a factor of 1 slows neither): the same whichever
    // section is the slowed one
    let mut as_it_is: Option<f64> = None;
    for &slowed in candidates {
        let short = traj.sections[slowed].duration();
        let mut own_best: Option<f64> = None;
        for &factor in &CORNER_SLOW_DOWNS {
            let known = as_it_is.filter(|_| factor <= 1.0);
            let overlap = known.unwrap_or_else(|| {
                let [a, b] = pair(slowed, factor);
                let margin = options.limit_margin;
                motion::timing::rough_corner_overlap(
                    &a,
                    &b,
                    &robot.limits,
                    margin,
                    most,
                    &mut keeps,
                )
            });
            if factor <= 1.0 {
                as_it_is = Some(overlap);
            }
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

/// Slack \[m\] added to [`tcp_moved`]'s bound on how far the TCP moved: far more than the
/// rounding of the forward kinematics and of the bound itself (about 1e-15 m).
const RULE_CHECK_SLACK: f64 = 1e-9;

/// The top rule at `top` and at the earlier tops (within [`RULE_RADIUS`] of their axes) for
/// the positions of a timing's scan ([`corner_at`]), with the same answer as forward
/// kinematics at every position but most of them without it: the TCP moves at most
/// `Σ |Δq_j| · R_j` from the last position computed (`R_j` the length of the chain from axis
/// `j` to the TCP, [`Robot::axis_reach`]), and where the rule holds, or
/// fails, for every TCP that near, that is the answer. The scan's positions are 1 ms or less
/// apart, mostly high above the rule's drop or far below it.
pub(crate) struct RuleCheck<'a> {
    robot: &'a Robot,
    rule: &'a TopCorner,
    top: &'a Vector3<f64>,
    earlier: &'a [Vector3<f64>],
    /// `R_j`; `None` for a chain with a prismatic joint (every position computed).
    reach: Option<Joints>,
    /// The last position computed and its TCP.
    last: Option<(Joints, Vector3<f64>)>,
    /// How many positions were computed.
    #[cfg(test)]
    computed: usize,
}

impl<'a> RuleCheck<'a> {
    /// The check of `rule` at `top` and at the `earlier` tops for `robot`.
    pub(crate) fn new(
        robot: &'a Robot,
        rule: &'a TopCorner,
        top: &'a Vector3<f64>,
        earlier: &'a [Vector3<f64>],
    ) -> Self {
        Self {
            robot,
            rule,
            top,
            earlier,
            reach: tcp_reach(robot),
            last: None,
            #[cfg(test)]
            computed: 0,
        }
    }

    /// Whether the TCP at `q` keeps the rule: at `top`, and at each earlier top whose axis it
    /// is within [`RULE_RADIUS`] of.
    pub(crate) fn keeps(&mut self, q: &Joints) -> bool {
        if let (Some(reach), Some((at, tcp))) = (&self.reach, &self.last) {
            if let Some(answer) = self.decided(tcp, tcp_moved(reach, at, q)) {
                return answer;
            }
        }
        let tcp = self.robot.tcp_pose(q).translation.vector;
        self.last = Some((*q, tcp));
        #[cfg(test)]
        {
            self.computed += 1;
        }
        let rule = self.rule;
        rule.keeps(self.top, &tcp)
            && self
                .earlier
                .iter()
                .all(|e| (tcp.x - e.x).hypot(tcp.y - e.y) >= RULE_RADIUS || rule.keeps(e, &tcp))
    }

    /// The rule's answer for every TCP within `moved` \[m\] of `tcp` where it is the same for
    /// all of them.
    fn decided(&self, tcp: &Vector3<f64>, moved: f64) -> Option<bool> {
        let rule = self.rule;
        // the rule at one top: high enough, or near its vertical
        let at = |p: &Vector3<f64>| match (
            rule.high_within(p, tcp, moved),
            rule.near_within(p, tcp, moved),
        ) {
            (Some(true), _) | (_, Some(true)) => Some(true),
            (Some(false), Some(false)) => Some(false),
            _ => None,
        };
        // at an earlier top: far from its axis, or the rule there
        let earlier = |e: &Vector3<f64>| match within(horizontal(tcp, e) - RULE_RADIUS, moved) {
            Some(true) => Some(true),
            Some(false) => at(e),
            None => at(e).filter(|&keeps| keeps),
        };
        let mut answer = at(self.top);
        for e in self.earlier {
            answer = match (answer, earlier(e)) {
                (Some(false), _) | (_, Some(false)) => Some(false),
                (Some(true), Some(true)) => Some(true),
                _ => None,
            };
            if answer == Some(false) {
                break;
            }
        }
        answer
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::Cell;

    /// The rule at `q` through the forward kinematics, as [`corner_at`] checked it before.
    fn exact(
        robot: &Robot,
        rule: &TopCorner,
        top: &Vector3<f64>,
        earlier: &[Vector3<f64>],
        q: &Joints,
    ) -> bool {
        let tcp = robot.tcp_pose(q).translation.vector;
        rule.keeps(top, &tcp)
            && earlier
                .iter()
                .all(|e| (tcp.x - e.x).hypot(tcp.y - e.y) >= RULE_RADIUS || rule.keeps(e, &tcp))
    }

    #[test]
    fn the_rule_check_answers_as_the_forward_kinematics_with_far_fewer_of_them() {
        let robot = Robot::agilus();
        let rule = TopCorner::cleared(&Cell::default());
        let near = [0.4, -0.6, 1.6, 0.0, 0.6, 0.0];
        let at = robot.tcp_pose(&near);
        let top = at.translation.vector;
        // an earlier top whose axis the TCP passes within the radius of, one it does not
        let earlier = [
            top + Vector3::new(0.03, 0.01, 0.02),
            top + Vector3::new(0.3, 0.0, 0.0),
        ];
        let ik = |dx: f64, dz: f64| {
            let mut p = at;
            p.translation.x += dx;
            p.translation.z += dz;
            robot.inverse_near(&p, &near).solutions[0].joints
        };
        // down the vertical and off it, at the lateral distance and on either side of it,
        // across the drop, the earlier top's radius and its drop, in fine and coarse steps
        let mut positions = Vec::new();
        for dx in [
            0.0,
            1e-4,
            rule.lateral - 1e-9,
            rule.lateral,
            rule.lateral + 1e-9,
            2e-3,
            0.03 - RULE_RADIUS,
            0.029,
            0.08,
        ] {
            for step in [5e-4, 7e-3] {
                let mut dz = 0.02;
                while dz > -rule.drop - 0.04 {
                    positions.push(ik(dx, dz));
                    dz -= step;
                }
                positions.push(ik(dx, -rule.drop));
                positions.push(ik(dx, -rule.drop - 1e-12));
            }
        }
        let mut check = RuleCheck::new(&robot, &rule, &top, &earlier);
        let mut answers = [0usize; 2];
        for q in &positions {
            let keeps = check.keeps(q);
            assert_eq!(keeps, exact(&robot, &rule, &top, &earlier, q), "{q:?}");
            answers[usize::from(keeps)] += 1;
        }
        // both answers, most of them without the forward kinematics
        assert!(answers[0] > 50 && answers[1] > 50, "{answers:?}");
        assert!(
            check.computed < positions.len() / 3,
            "{} of {}",
            check.computed,
            positions.len()
        );
    }

    #[test]
    fn the_bound_decides_only_where_every_tcp_that_near_agrees() {
        let rule = TopCorner::cleared(&Cell::default());
        let top = Vector3::new(0.5, 0.0, 0.4);
        let tcp = top + Vector3::new(0.0, 0.0, -rule.drop + 0.01);
        assert_eq!(rule.high_within(&top, &tcp, 0.009), Some(true));
        assert_eq!(rule.high_within(&top, &tcp, 0.011), None);
        assert_eq!(
            rule.high_within(&top, &(tcp - 0.02 * Vector3::z()), 0.009),
            Some(false)
        );
        let off = top + Vector3::new(3e-4, 4e-4, 0.0); // 0.5 mm off
        assert_eq!(rule.near_within(&top, &off, 0.0), Some(true));
        assert_eq!(rule.near_within(&top, &off, 1e-6), None);
        assert_eq!(
            rule.near_within(&top, &(off + Vector3::x() * 1e-3), 1e-4),
            Some(false)
        );
        // the reach bounds how far the TCP moves between two positions
        let robot = Robot::agilus();
        let reach = tcp_reach(&robot).unwrap();
        let (a, b) = (
            [0.3, -1.2, 1.9, 0.5, 0.7, -2.0],
            [0.35, -1.1, 1.8, 0.4, 0.9, -1.5],
        );
        let moved =
            (robot.tcp_pose(&a).translation.vector - robot.tcp_pose(&b).translation.vector).norm();
        assert!(moved <= tcp_moved(&reach, &a, &b), "{moved}");
    }
}
