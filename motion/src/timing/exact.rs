//! A trajectory exactly through its waypoints: per stop-to-stop section, a natural cubic
//! spline through the section's points ([`JointSpline`], C²) followed in time by a
//! [`Timeline`] of its parameter from the convex time-optimal program ([`super::convex`],
//! with [`super::jerk`] for jerk limits).

use super::convex::{self, Bounds};
use super::grid::Grid;
use super::spline::JointSpline;
use super::timeline::Timeline;
use super::JointLimits;
use crate::sample::{Sample, Timed};
use crate::Joints;

/// One section from a stop to the next.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactSection {
    /// The spline through the section's points (`None`: the points are all one).
    pub spline: Option<JointSpline>,
    /// The spline's parameter against time.
    pub timeline: Timeline,
    /// For each point given, the time `[s]` (before any slow-down) the section passes it.
    pub passages: Vec<f64>,
    start: Joints,
    end: Joints,
    stretch: f64,
}

/// Figures of building one section.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SectionFigures {
    /// Grid points.
    pub grid_points: usize,
    /// Convex programs solved.
    pub programs: usize,
    /// Interior-point iterations, all programs together.
    pub iterations: u32,
}

/// Why a section could not be built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SectionProblem {
    /// The spline leaves the position limits between points `k` and `k + 1` (of those given).
    LeavesLimits(usize),
    /// The solver found no solution.
    Unsolved,
}

/// How a section is timed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionOptions {
    /// Largest grid step `[rad]`.
    pub step: f64,
    /// Fewest grid intervals between consecutive points.
    pub min_per_knot: usize,
    /// Velocity and acceleration limits kept, reduced by this fraction.
    pub margin: f64,
    /// Jerk limits kept, reduced by this fraction (`None`: no jerk limit).
    pub jerk_margin: Option<f64>,
}

impl ExactSection {
    /// Times the section through `points` (from rest to rest) within `limits`.
    ///
    /// # Errors
    /// [`SectionProblem`] when the spline leaves the position limits or no solution is found.
    pub fn new(
        points: &[Joints],
        limits: &JointLimits,
        options: &SectionOptions,
    ) -> Result<(Self, SectionFigures), SectionProblem> {
        let mut kept: Vec<Joints> = Vec::with_capacity(points.len());
        let mut which = Vec::with_capacity(points.len());
        for p in points {
            let same = kept.last().is_some_and(|l: &Joints| {
                (0..6).map(|j| (p[j] - l[j]).powi(2)).sum::<f64>() < 1e-24
            });
            if !same {
                kept.push(*p);
            }
            which.push(kept.len() - 1);
        }
        let (start, end) = (points[0], points[points.len() - 1]);
        let still = |passages| {
            let section = Self {
                spline: None,
                timeline: Timeline::new(&[0.0], &convex::GridSolution::rest(), false),
                passages,
                start,
                end,
                stretch: 1.0,
            };
            Ok((section, SectionFigures::default()))
        };
        if kept.len() < 2 {
            return still(vec![0.0; points.len()]);
        }
        let spline = JointSpline::new(&kept).ok_or(SectionProblem::Unsolved)?;
        for i in 0..spline.intervals() {
            for j in 0..6 {
                let (lo, hi) = spline.interval_range(i, j);
                if lo < limits.lower[j] || hi > limits.upper[j] {
                    let k = which.iter().rposition(|&w| w == i).unwrap_or(0);
                    return Err(SectionProblem::LeavesLimits(k));
                }
            }
        }
        let grid = Grid::new(&spline, options.step, options.min_per_knot);
        let keep = 1.0 - options.margin;
        let bounds = Bounds {
            velocity: limits.max_velocity.map(|v| v * keep),
            acceleration: limits.max_acceleration.map(|a| a * keep),
        };
        let mut figures = SectionFigures {
            grid_points: grid.s.len(),
            programs: 1,
            iterations: 0,
        };
        let plain = convex::solve(&grid, &bounds, None).ok_or(SectionProblem::Unsolved)?;
        figures.iterations += plain.iterations;
        let (solution, node_a) = match options.jerk_margin {
            None => (plain, false),
            Some(m) => {
                let jerk = limits.max_jerk.map(|x| x * (1.0 - m));
                let (sol, programs) = super::jerk::solve_with_jerk(&grid, &bounds, &jerk, &plain)
                    .ok_or(SectionProblem::Unsolved)?;
                figures.programs += programs;
                figures.iterations += sol.iterations;
                (sol, true)
            }
        };
        let timeline = Timeline::new(&grid.s, &solution, node_a);
        let passages = which.iter().map(|&w| timeline.t[grid.knots[w]]).collect();
        let section = Self {
            spline: Some(spline),
            timeline,
            passages,
            start,
            end,
            stretch: 1.0,
        };
        Ok((section, figures))
    }

    /// Runs the section `factor` (> 1) times slower: velocities shrink by the factor,
    /// accelerations by its square, jerks by its cube.
    pub fn slow_down(&mut self, factor: f64) {
        if factor.is_finite() && factor > 1.0 {
            self.stretch *= factor;
        }
    }

    /// How many times slower than its program the section runs.
    pub fn time_scale(&self) -> f64 {
        self.stretch
    }

    /// Duration `[s]`.
    pub fn duration(&self) -> f64 {
        self.stretch * self.timeline.duration()
    }

    /// Position, velocity, acceleration and jerk at local time `t`.
    pub fn state(&self, t: f64) -> [Joints; 4] {
        let Some(spline) = &self.spline else {
            return [self.start, [0.0; 6], [0.0; 6], [0.0; 6]];
        };
        if t >= self.duration() {
            return [self.end, [0.0; 6], [0.0; 6], [0.0; 6]];
        }
        let k = self.stretch;
        let (s, sd, sdd, sddd) = self.timeline.at(t / k);
        let (sd, sdd, sddd) = (sd / k, sdd / (k * k), sddd / (k * k * k));
        let [q, d1, d2, d3] = spline.eval(s);
        let mut out = [q, [0.0; 6], [0.0; 6], [0.0; 6]];
        for j in 0..6 {
            out[1][j] = d1[j] * sd;
            out[2][j] = d1[j] * sdd + d2[j] * sd * sd;
            out[3][j] = d1[j] * sddd + 3.0 * d2[j] * sd * sdd + d3[j] * sd * sd * sd;
        }
        out
    }
}

/// Sections one after the other, each from rest to rest.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactTrajectory {
    /// The sections.
    pub sections: Vec<ExactSection>,
    /// Start time of each section `[s]`.
    pub starts: Vec<f64>,
    /// The time `[s]` each waypoint is passed.
    pub waypoint_times: Vec<f64>,
}

impl ExactTrajectory {
    /// The trajectory of `sections` in order; each section's first point is the last of the
    /// one before (its passage is not repeated in the waypoint times).
    pub fn new(sections: Vec<ExactSection>) -> Self {
        let mut out = Self {
            sections,
            starts: Vec::new(),
            waypoint_times: Vec::new(),
        };
        out.update();
        out
    }

    /// Start times and waypoint times after a section changed.
    pub fn update(&mut self) {
        self.starts.clear();
        self.waypoint_times.clear();
        let mut acc = 0.0;
        for (i, sec) in self.sections.iter().enumerate() {
            self.starts.push(acc);
            let skip = usize::from(i > 0);
            self.waypoint_times.extend(
                sec.passages[skip..]
                    .iter()
                    .map(|p| acc + p * sec.time_scale()),
            );
            acc += sec.duration();
        }
    }

    /// Index of the section running at `t`.
    pub fn locate(&self, t: f64) -> usize {
        self.starts
            .partition_point(|&s| s <= t)
            .saturating_sub(1)
            .min(self.sections.len().saturating_sub(1))
    }
}

impl Timed for ExactTrajectory {
    fn duration(&self) -> f64 {
        match (self.starts.last(), self.sections.last()) {
            (Some(s), Some(sec)) => s + sec.duration(),
            _ => 0.0,
        }
    }

    fn sample_at(&self, t: f64) -> Sample {
        let k = self.locate(t);
        let st = match self.sections.get(k) {
            Some(sec) => sec.state(t - self.starts[k]),
            None => [[0.0; 6]; 4],
        };
        Sample {
            time: t,
            positions: st[0],
            velocities: st[1],
            accelerations: st[2],
            jerks: st[3],
        }
    }
}
