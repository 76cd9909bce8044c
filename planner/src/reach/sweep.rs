//! The reach sweep: move one bar (or the whole row of bars, with the table under it) over an
//! x–y grid and check every layout; map where it is workable as an SVG heat map and a CSV.
//!
//! Layouts are checked in parallel with rayon; the result is collected in grid order, so it is
//! the same whatever the number of threads.

use std::fmt::Write as _;
use std::time::Instant;

use rayon::prelude::*;
use robots::Robot;
use serde::Serialize;

use super::map::{viridis, xml_text, MapFrame, INVALID, NO_FIGURE, UNWORKABLE};
use super::{check_layout, ReachError, ReachFailure, ReachOptions};
use crate::cell::Cell;

/// The most layouts one sweep may check.
pub const MAX_POINTS: u64 = 1_000_000;

/// One axis of the grid: `min`, `min + step`, … up to `max` (inclusive, within 1e-9 step).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GridAxis {
    /// First value \[m\].
    pub min: f64,
    /// Last value at most \[m\].
    pub max: f64,
    /// Step \[m\].
    pub step: f64,
}

impl GridAxis {
    /// Checks the axis: finite values, step > 0, max ≥ min.
    ///
    /// # Errors
    /// [`ReachError::BadStep`], [`ReachError::EmptyGrid`], [`ReachError::BadGrid`].
    pub fn validate(&self, axis: &str) -> Result<(), ReachError> {
        let limit = crate::cell::MAX_COORDINATE_M;
        if !((-limit..=limit).contains(&self.min) && (-limit..=limit).contains(&self.max)) {
            return Err(ReachError::BadGrid {
                text: format!(
                    "{axis}={}:{}:{}",
                    kinematics::Readable(self.min),
                    kinematics::Readable(self.max),
                    kinematics::Readable(self.step)
                ),
                expected: "MIN and MAX within ±100 m",
            });
        }
        if !(self.step.is_finite() && self.step >= 1e-4) {
            return Err(ReachError::BadStep {
                axis: axis.to_owned(),
                step: self.step,
            });
        }
        if self.max < self.min {
            return Err(ReachError::EmptyGrid {
                axis: axis.to_owned(),
                min: self.min,
                max: self.max,
            });
        }
        Ok(())
    }

    /// Number of values (saturating: an axis too fine to count gives `u64::MAX`, which
    /// [`SweepSpec::validate`] refuses).
    pub fn count(&self) -> u64 {
        let steps = ((self.max - self.min) / self.step + 1e-9).floor();
        (steps.min(u64::MAX as f64) as u64).saturating_add(1)
    }

    /// The `i`-th value \[m\] (computed, not accumulated).
    pub fn value(&self, i: u64) -> f64 {
        self.min + i as f64 * self.step
    }
}

/// Parses `x=MIN:MAX:STEP,y=MIN:MAX:STEP` (metres; the axes in either order, both needed).
///
/// # Errors
/// [`ReachError::BadGrid`] for text that does not parse, and the errors of
/// [`GridAxis::validate`].
pub fn parse_grid(text: &str) -> Result<(GridAxis, GridAxis), ReachError> {
    const EXPECTED: &str = "expected x=MIN:MAX:STEP,y=MIN:MAX:STEP in metres";
    let bad = || ReachError::BadGrid {
        text: text.to_owned(),
        expected: EXPECTED,
    };
    let (mut x, mut y) = (None, None);
    for part in text.split(',') {
        let (name, range) = part.trim().split_once('=').ok_or_else(bad)?;
        let nums: Vec<&str> = range.split(':').collect();
        if nums.len() != 3 {
            return Err(bad());
        }
        let mut v = [0.0; 3];
        for (slot, s) in v.iter_mut().zip(&nums) {
            *slot = s.trim().parse::<f64>().map_err(|_| bad())?;
        }
        let axis = GridAxis {
            min: v[0],
            max: v[1],
            step: v[2],
        };
        let slot = match name.trim() {
            "x" => &mut x,
            "y" => &mut y,
            _ => return Err(bad()),
        };
        if slot.is_some() {
            return Err(bad());
        }
        *slot = Some(axis);
    }
    let (x, y) = (x.ok_or_else(bad)?, y.ok_or_else(bad)?);
    x.validate("x")?;
    y.validate("y")?;
    Ok((x, y))
}

/// What to sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SweepSpec {
    /// The x axis: the bar's x (or the row centre's) \[m\].
    pub x: GridAxis,
    /// The y axis \[m\].
    pub y: GridAxis,
    /// The bar to move (1 … 3) — on a stacking cell the place (1-based, in the order of its
    /// `[[places]]`); `None` moves the whole row (a stacking cell: every place) and the table
    /// with it, keeping the centre (mean of the bars' or places' positions) at the grid point.
    pub bar: Option<u8>,
}

impl SweepSpec {
    /// Checks the axes, the bar and the number of points.
    ///
    /// # Errors
    /// As [`GridAxis::validate`], [`ReachError::BarOutOfRange`], [`ReachError::TooManyPoints`].
    pub fn validate(&self) -> Result<(), ReachError> {
        self.x.validate("x")?;
        self.y.validate("y")?;
        if let Some(b) = self.bar {
            if !(1..=3).contains(&b) {
                return Err(ReachError::BarOutOfRange { bar: b.into() });
            }
        }
        let count = self.x.count().saturating_mul(self.y.count());
        if count > MAX_POINTS {
            return Err(ReachError::TooManyPoints {
                count,
                max: MAX_POINTS,
            });
        }
        Ok(())
    }

    /// [`SweepSpec::validate`] for `cell`: on a stacking cell the place moved is one of its
    /// places (1 … the number of places).
    ///
    /// # Errors
    /// As [`SweepSpec::validate`]; [`ReachError::PlaceOutOfRange`].
    pub fn validate_for(&self, cell: &Cell) -> Result<(), ReachError> {
        if !cell.is_stacking() {
            return self.validate();
        }
        let places = cell.place_count();
        match self.bar {
            Some(p) if !(1..=places).contains(&usize::from(p)) => {
                Err(ReachError::PlaceOutOfRange { place: p, places })
            }
            _ => Self { bar: None, ..*self }.validate(),
        }
    }

    /// The layout at grid point (x, y).
    pub fn layout(&self, cell: &Cell, x: f64, y: f64) -> Cell {
        let mut c = cell.clone();
        let mut positions: Vec<&mut [f64; 3]> = if cell.is_stacking() {
            c.places.iter_mut().map(|p| &mut p.position).collect()
        } else {
            c.bars.iter_mut().map(|b| &mut b.position).collect()
        };
        match self.bar {
            Some(b) => {
                let p = &mut positions[usize::from(b) - 1];
                p[0] = x;
                p[1] = y;
            }
            None => {
                let n = positions.len().max(1) as f64;
                let cx = positions.iter().map(|p| p[0]).sum::<f64>() / n;
                let cy = positions.iter().map(|p| p[1]).sum::<f64>() / n;
                let (dx, dy) = (x - cx, y - cy);
                for p in &mut positions {
                    p[0] += dx;
                    p[1] += dy;
                }
                c.table.center[0] += dx;
                c.table.center[1] += dy;
            }
        }
        c
    }
}

/// Why a layout of the sweep is not workable: the kind, which the maps colour, and the text
/// of the first failure (what the CSV, the JSON and the maps' hover texts show).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SweepReason {
    /// The layout itself is invalid ([`ReachFailure::InvalidLayout`]): bars off the table or
    /// overlapping, a task that cannot be solved.
    InvalidLayout(String),
    /// A valid layout where the robot cannot do the task (any other [`ReachFailure`]).
    Unworkable(String),
}

impl SweepReason {
    /// The reason of `failure`.
    pub fn of(failure: &ReachFailure) -> Self {
        match failure {
            ReachFailure::InvalidLayout { .. } => Self::InvalidLayout(failure.to_string()),
            _ => Self::Unworkable(failure.to_string()),
        }
    }

    /// The reason of a part file's `reason` field: the text [`ReachFailure`]'s display gave
    /// it, whose kind its words say (`invalid layout: …`).
    pub(super) fn from_text(text: String) -> Self {
        match text.starts_with(INVALID_LAYOUT) {
            true => Self::InvalidLayout(text),
            false => Self::Unworkable(text),
        }
    }

    /// The text.
    pub fn text(&self) -> &str {
        match self {
            Self::InvalidLayout(t) | Self::Unworkable(t) => t,
        }
    }
}

/// How [`ReachFailure::InvalidLayout`]'s text begins.
const INVALID_LAYOUT: &str = "invalid layout:";

impl std::fmt::Display for SweepReason {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.text())
    }
}

impl Serialize for SweepReason {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.text())
    }
}

/// One layout of the sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// Grid x \[m\].
    pub x: f64,
    /// Grid y \[m\].
    pub y: f64,
    /// Workable.
    pub workable: bool,
    /// Least margin to a joint limit over the layout's poses \[rad\].
    pub worst_limit_margin: Option<f64>,
    /// The first failure (written as its text).
    pub reason: Option<SweepReason>,
    /// The predicted cycle time of a workable layout \[s\] (with
    /// [`ReachOptions::cycle_time`]).
    pub cycle_time: Option<f64>,
    /// Moves of the plan timed.
    pub moves: Option<usize>,
    /// Why a workable layout got no cycle time.
    pub cycle_time_error: Option<String>,
}

/// The result of [`sweep`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepResult {
    /// What was swept.
    pub spec: SweepSpec,
    /// Grid size along x.
    pub nx: u64,
    /// Grid size along y.
    pub ny: u64,
    /// Every layout, row by row (y outer, x inner), in grid order.
    pub points: Vec<SweepPoint>,
    /// How many are workable.
    pub workable: usize,
    /// Wall-clock time \[s\] (changes from run to run; not written into the CSV or SVG).
    pub seconds: f64,
    /// The task costs of the plans timed, when cycle times were predicted
    /// ([`ReachOptions::cycle_time`]).
    pub cycle_time: Option<crate::feasibility::TaskCosts>,
    /// The cell as given: the layout the sweep moves its bar (or row) from, drawn on the maps.
    pub cell: Cell,
}

/// Checks every layout of the grid, in parallel, in grid order. `progress` is called once per
/// layout checked (from any thread).
///
/// # Errors
/// As [`SweepSpec::validate`].
pub fn sweep(
    cell: &Cell,
    robot: &Robot,
    spec: &SweepSpec,
    options: &ReachOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepResult, ReachError> {
    spec.validate_for(cell)?;
    let start = Instant::now();
    let (nx, ny) = (spec.x.count(), spec.y.count());
    let points: Vec<SweepPoint> = (0..nx * ny)
        .into_par_iter()
        .map(|k| {
            let p = check_point(cell, robot, spec, options, k);
            progress();
            p
        })
        .collect();
    let workable = points.iter().filter(|p| p.workable).count();
    Ok(SweepResult {
        spec: *spec,
        nx,
        ny,
        points,
        workable,
        seconds: start.elapsed().as_secs_f64(),
        cycle_time: options.cycle_time,
        cell: cell.clone(),
    })
}

/// Checks the layout at grid index `k` (row by row: y outer, x inner) of a validated `spec`.
pub(super) fn check_point(
    cell: &Cell,
    robot: &Robot,
    spec: &SweepSpec,
    options: &ReachOptions,
    k: u64,
) -> SweepPoint {
    let nx = spec.x.count();
    let (x, y) = (spec.x.value(k % nx), spec.y.value(k / nx));
    let layout = spec.layout(cell, x, y);
    if layout.is_stacking() {
        let r = super::places::check_place_layout(&layout, robot);
        let cycle = options
            .cycle_time
            .map(|costs| super::places::place_cycle_time(&layout, robot, costs, r.workable));
        return SweepPoint {
            x,
            y,
            workable: r.workable,
            worst_limit_margin: r.worst_limit_margin,
            reason: r.reason,
            cycle_time: cycle.as_ref().and_then(|c| c.seconds()),
            moves: cycle
                .as_ref()
                .and_then(|c| c.predicted.as_ref())
                .map(|p| p.moves),
            cycle_time_error: cycle.and_then(|c| c.error),
        };
    }
    let r = check_layout(&layout, robot, options);
    let cycle = r.cycle_time.as_ref();
    SweepPoint {
        x,
        y,
        workable: r.workable,
        worst_limit_margin: r.worst_limit_margin(),
        cycle_time: cycle.and_then(|c| c.seconds()),
        moves: cycle.and_then(|c| c.predicted.as_ref()).map(|p| p.moves),
        cycle_time_error: cycle.and_then(|c| c.error.clone()),
        reason: r.reason.as_ref().map(SweepReason::of),
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

impl SweepResult {
    /// The CSV: `x_m,y_m,workable,worst_limit_margin_rad,reason`, one row per layout; with
    /// cycle times, `x_m,y_m,workable,worst_limit_margin_rad,cycle_time_s,moves,reason` (empty
    /// for an unworkable layout; a workable one without a prediction says why in `reason`).
    pub fn csv(&self) -> String {
        let timed = self.cycle_time.is_some();
        let mut out = String::from(if timed {
            "x_m,y_m,workable,worst_limit_margin_rad,cycle_time_s,moves,reason\n"
        } else {
            "x_m,y_m,workable,worst_limit_margin_rad,reason\n"
        });
        for p in &self.points {
            let cycle = if timed {
                format!(
                    "{},{},",
                    p.cycle_time.map_or(String::new(), |t| format!("{t:.6}")),
                    p.moves.map_or(String::new(), |m| m.to_string())
                )
            } else {
                String::new()
            };
            let reason = match (&p.reason, &p.cycle_time_error) {
                (Some(r), _) => r.text().to_owned(),
                (None, Some(e)) => format!("cycle time not predicted: {e}"),
                (None, None) => String::new(),
            };
            let _ = writeln!(
                out,
                "{:.6},{:.6},{},{},{cycle}{}",
                p.x,
                p.y,
                u8::from(p.workable),
                p.worst_limit_margin
                    .map_or(String::new(), |m| format!("{m:.6}")),
                csv_field(&reason)
            );
        }
        out
    }

    /// The workable layout with the shortest predicted cycle time (the first in grid order on
    /// a tie), if cycle times were predicted and any layout got one.
    pub fn fastest(&self) -> Option<&SweepPoint> {
        self.points
            .iter()
            .filter(|p| p.cycle_time.is_some_and(f64::is_finite))
            .fold(None, |best: Option<&SweepPoint>, p| match best {
                Some(b) if b.cycle_time <= p.cycle_time => Some(b),
                _ => Some(p),
            })
    }

    /// The longest predicted cycle time of a workable layout \[s\].
    pub fn slowest_cycle_time(&self) -> Option<f64> {
        self.points
            .iter()
            .filter_map(|p| p.cycle_time.filter(|t| t.is_finite()))
            .max_by(f64::total_cmp)
    }

    /// What the sweep moved, in words.
    fn what(&self) -> String {
        match (self.spec.bar, self.cell.is_stacking()) {
            (Some(p), true) => format!("place {}", self.cell.place_name(p.into())),
            (None, true) => "the layout of places".to_owned(),
            (Some(b), false) => format!("bar {b}"),
            (None, false) => "the row of bars".to_owned(),
        }
    }

    /// Whether point `p` failed as an invalid layout (rather than an unreachable one).
    fn invalid(p: &SweepPoint) -> bool {
        matches!(p.reason, Some(SweepReason::InvalidLayout(_)))
    }

    /// The squares, axes, cell outline, scale and legend of a map; `fill` gives each point's
    /// colour and hover text.
    fn map(
        &self,
        title: &[&str],
        fill: impl Fn(&SweepPoint) -> (String, String),
        scale: (&str, Vec<(f64, String)>),
        swatches: &[(&str, &str)],
        legend: &[&str],
        extra: impl Fn(&MapFrame, &mut String),
    ) -> String {
        let frame = MapFrame::new(self, title);
        let mut body = String::new();
        for (k, p) in self.points.iter().enumerate() {
            let (x, y) = frame.square(k);
            let (colour, label) = fill(p);
            let _ = writeln!(
                body,
                "<rect class=\"layout\" x=\"{x:.1}\" y=\"{y:.1}\" width=\"{c:.1}\" height=\"{c:.1}\" fill=\"{colour}\"><title>x {:.3} m, y {:.3} m: {}</title></rect>",
                p.x,
                p.y,
                xml_text(&label),
                c = frame.cell
            );
        }
        extra(&frame, &mut body);
        let mut notes = frame.cell_outline(&mut body, self);
        let below_axes = frame.axes(&mut body);
        let below_scale = frame.scale(&mut body, scale.0, &scale.1);
        notes.extend(legend.iter().map(|l| (*l).to_owned()));
        let height = frame.legend(
            &mut body,
            below_axes.max(below_scale + 8.0),
            swatches,
            &notes,
        );
        let mut out = frame.open(height);
        out.push_str(&body);
        out
    }

    /// The SVG heat map: one square per layout, x to the right, y up (the base frame seen from
    /// above), with axis ticks in metres; workable layouts coloured on the viridis scale by
    /// their least margin to a joint limit (yellow the most, with the scale drawn at the right
    /// in degrees), unworkable ones light grey, invalid layouts mid grey; over them the cell as
    /// given (the table's outline, the bars, the place the sweep moves from ringed) and the
    /// robot base.
    pub fn svg(&self) -> String {
        let best = self
            .points
            .iter()
            .filter_map(|p| p.worst_limit_margin)
            .fold(1e-9, f64::max);
        let title = format!(
            "Where {} may stand: {} of {} layouts workable",
            self.what(),
            self.workable,
            self.points.len()
        );
        let labels = [0.0, 0.5, 1.0]
            .iter()
            .map(|f| (*f, format!("{:.1}°", (f * best).to_degrees())))
            .collect();
        self.map(
            &[
                &title,
                "colour: a workable layout's least margin to a joint limit over the task's poses",
            ],
            |p| {
                if p.workable {
                    let m = p.worst_limit_margin.unwrap_or(0.0);
                    (
                        viridis(m / best),
                        format!("workable, least joint-limit margin {:.1}°", m.to_degrees()),
                    )
                } else if Self::invalid(p) {
                    (
                        INVALID.to_owned(),
                        p.reason
                            .as_ref()
                            .map_or_else(String::new, |r| r.text().to_owned()),
                    )
                } else {
                    (
                        UNWORKABLE.to_owned(),
                        p.reason
                            .as_ref()
                            .map_or_else(String::new, |r| r.text().to_owned()),
                    )
                }
            },
            ("limit margin", labels),
            &[(UNWORKABLE, "unworkable"), (INVALID, "invalid layout")],
            &[
                OUTLINE_LEGEND[0],
                OUTLINE_LEGEND[1],
                "hover a square for its figures (the reason, where unworkable)",
            ],
            |_, _| {},
        )
    }
}

/// What the outline of the cell as given means, on both maps.
const OUTLINE_LEGEND: [&str; 2] = [
    "dashed: the table as given · white circles: the bars as given",
    "orange ring: the layout as given · crossed circle: the robot base (A1 axis)",
];

/// The fill and the hover text of one layout's square in the cycle-time map; `scale` maps a
/// cycle time to the colour scale's 0 … 1.
fn cycle_time_square(p: &SweepPoint, scale: &dyn Fn(f64) -> f64) -> (String, String) {
    match (p.workable, p.cycle_time) {
        (true, Some(t)) => (
            viridis(scale(t)),
            format!(
                "{t:.3} s ({} moves)",
                p.moves.map_or("?".to_owned(), |m| m.to_string())
            ),
        ),
        (true, None) => (
            NO_FIGURE.to_owned(),
            format!(
                "workable, no cycle time: {}",
                p.cycle_time_error.as_deref().unwrap_or("not predicted")
            ),
        ),
        (false, _) => (
            if SweepResult::invalid(p) {
                INVALID
            } else {
                UNWORKABLE
            }
            .to_owned(),
            p.reason
                .as_ref()
                .map_or_else(String::new, |r| r.text().to_owned()),
        ),
    }
}

impl SweepResult {
    /// The cycle-time heat map (with [`ReachOptions::cycle_time`]): one square per layout as in
    /// [`SweepResult::svg`], workable layouts coloured by their predicted cycle time on the
    /// viridis scale (yellow the fastest, dark purple the slowest, with the scale drawn at the
    /// right), unworkable layouts light grey, invalid ones mid grey, workable ones without a
    /// prediction black; the fastest layout framed in red; the cell as given over them.
    pub fn cycle_time_svg(&self) -> String {
        let plan = match self.cycle_time {
            Some(crate::feasibility::TaskCosts::Time) => "time-cost plan (--task-costs time)",
            _ => "fewest-moves plan (tamp plan's default)",
        };
        let fastest = self.fastest();
        let (lo, hi) = (
            fastest.and_then(|p| p.cycle_time).unwrap_or(0.0),
            self.slowest_cycle_time().unwrap_or(0.0),
        );
        let scale = |t: f64| {
            if hi > lo {
                (hi - t) / (hi - lo)
            } else {
                1.0
            }
        };
        let headline = match fastest {
            Some(p) => format!(
                "fastest {:.3} s at x {:.3} m, y {:.3} m",
                p.cycle_time.unwrap_or(f64::NAN),
                p.x,
                p.y
            ),
            None => "no workable layout".to_owned(),
        };
        let title = format!("Predicted cycle time where {} may stand", self.what());
        let subtitle = format!("the {plan}, as tamp plan times it (optimised timing)");
        let labels = if fastest.is_some() {
            (0..5)
                .map(|tick| {
                    let f = f64::from(tick) / 4.0;
                    (1.0 - f, format!("{:.2} s", lo + f * (hi - lo)))
                })
                .collect()
        } else {
            Vec::new()
        };
        let fastest_at = fastest.and_then(|f| self.points.iter().position(|p| std::ptr::eq(p, f)));
        self.map(
            &[&title, &headline, &subtitle],
            |p| cycle_time_square(p, &scale),
            ("cycle time", labels),
            &[
                (UNWORKABLE, "unworkable"),
                (INVALID, "invalid layout"),
                (NO_FIGURE, "workable, not timed"),
            ],
            &[
                "colour: the cycle time of a workable layout (yellow = fastest, framed in red)",
                OUTLINE_LEGEND[0],
                OUTLINE_LEGEND[1],
                "hover a square for its figures (the reason, where unworkable)",
            ],
            |frame, out| {
                if let Some(k) = fastest_at {
                    let (x, y) = frame.square(k);
                    let c = frame.cell;
                    let _ = writeln!(
                        out,
                        "<rect class=\"fastest\" x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"rgb(220,0,0)\" stroke-width=\"2\"><title>fastest</title></rect>",
                        x - 1.0,
                        y - 1.0,
                        c + 2.0,
                        c + 2.0
                    );
                }
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reach::robot_for_cell;

    #[test]
    fn grids_parse_and_bad_ones_say_why() {
        let (x, y) = parse_grid("x=0.3:0.7:0.1,y=-0.2:0.2:0.05").unwrap();
        assert_eq!(x.count(), 5);
        assert_eq!(y.count(), 9);
        let (x2, _) = parse_grid(" y=0:0:1 , x=0.5:0.5:0.01").unwrap();
        assert_eq!(x2.count(), 1);
        assert!(matches!(
            parse_grid("x=0:1:0,y=0:1:0.1"),
            Err(ReachError::BadStep { .. })
        ));
        assert!(matches!(
            parse_grid("x=1:0:0.1,y=0:1:0.1"),
            Err(ReachError::EmptyGrid { .. })
        ));
        for bad in [
            "",
            "x=0:1:0.1",
            "x=0:1,y=0:1:1",
            "z=0:1:1,y=0:1:1",
            "x=a:1:1,y=0:1:1",
        ] {
            assert!(
                matches!(parse_grid(bad), Err(ReachError::BadGrid { .. })),
                "{bad}"
            );
        }
    }

    #[test]
    fn a_bar_outside_one_to_three_is_refused() {
        let (x, y) = parse_grid("x=0.4:0.5:0.1,y=0:0:1").unwrap();
        for bar in [0, 4] {
            let spec = SweepSpec {
                x,
                y,
                bar: Some(bar),
            };
            assert!(matches!(
                spec.validate(),
                Err(ReachError::BarOutOfRange { .. })
            ));
        }
    }

    #[test]
    fn same_result_whatever_the_number_of_threads() {
        let cell = Cell::default();
        let robot = robot_for_cell(&cell).unwrap();
        let (x, y) = parse_grid("x=0.2:1.2:0.1,y=-0.6:0.6:0.2").unwrap();
        let spec = SweepSpec { x, y, bar: Some(3) };
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| sweep(&cell, &robot, &spec, &ReachOptions::default(), &|| {}))
                .unwrap()
        };
        let (one, three) = (run(1), run(3));
        assert_eq!(one.points, three.points);
        assert_eq!(one.csv(), three.csv());
        assert_eq!(one.svg(), three.svg());
        // The map has both outcomes: the sweep decides something.
        assert!(one.workable > 0 && one.workable < one.points.len());
        assert_eq!(one.points.len(), 11 * 7);
    }

    #[test]
    fn the_fastest_layout_is_the_first_minimum_and_the_map_draws_its_scale() {
        let (x, y) = parse_grid("x=0.4:0.7:0.1,y=0:0:1").unwrap();
        let point = |x: f64, t: Option<f64>| SweepPoint {
            x,
            y: 0.0,
            workable: t.is_some(),
            worst_limit_margin: t.map(|_| 0.5),
            reason: t
                .is_none()
                .then(|| SweepReason::Unworkable("bar 1, approach: unreachable".to_owned())),
            cycle_time: t,
            moves: t.map(|_| 7),
            cycle_time_error: None,
        };
        let result = SweepResult {
            spec: SweepSpec { x, y, bar: None },
            nx: 4,
            ny: 1,
            points: vec![
                point(0.4, Some(23.5)),
                point(0.5, Some(21.25)),
                point(0.6, None),
                point(0.7, Some(21.25)),
            ],
            workable: 3,
            seconds: 0.0,
            cycle_time: Some(crate::feasibility::TaskCosts::Moves),
            cell: Cell::default(),
        };
        let fastest = result.fastest().unwrap();
        assert_eq!((fastest.x, fastest.cycle_time), (0.5, Some(21.25)));
        assert_eq!(result.slowest_cycle_time(), Some(23.5));
        let svg = result.cycle_time_svg();
        assert!(
            svg.contains("fastest 21.250 s at x 0.500 m, y 0.000 m"),
            "{svg}"
        );
        for tick in ["21.25 s", "22.38 s", "23.50 s"] {
            assert!(svg.contains(&format!(">{tick}</text>")), "{tick}: {svg}");
        }
        // the fastest squares yellow, the slowest dark purple, the unworkable one grey
        assert_eq!(svg.matches("fill=\"rgb(253,231,37)\"").count(), 3, "{svg}");
        assert!(svg.contains("fill=\"rgb(68,1,84)\""));
        assert!(svg.contains("fill=\"rgb(225,225,225)\""));
        let csv = result.csv();
        assert!(
            csv.contains("\n0.400000,0.000000,1,0.500000,23.500000,7,\n"),
            "{csv}"
        );
        assert!(
            csv.contains("\n0.600000,0.000000,0,,,,\"bar 1, approach: unreachable\"\n"),
            "{csv}"
        );
    }

    /// The number in attribute `name` of the first tag of `text` that has it.
    fn attr(text: &str, name: &str) -> f64 {
        let key = format!(" {name}=\"");
        let at = text.find(&key).unwrap_or_else(|| panic!("no {name}")) + key.len();
        let len = text[at..].find('"').expect("closed attribute");
        text[at..at + len].parse().expect("a number")
    }

    /// The `(x, y)` attributes named of every tag of `svg` with `class="{class}"`.
    fn placed(svg: &str, class: &str, x: &str, y: &str) -> Vec<(f64, f64)> {
        svg.match_indices(&format!("class=\"{class}\""))
            .map(|(i, _)| {
                let start = svg[..i].rfind('<').unwrap();
                let tag = &svg[start..start + svg[start..].find('>').unwrap()];
                (attr(tag, x), attr(tag, y))
            })
            .collect()
    }

    /// Both maps of a bar sweep and a row sweep: every text inside the viewBox, ticks at round
    /// metres where the squares of those values are, the bars as given and the place the sweep
    /// moves from drawn at their coordinates, the robot base at the origin, the colour scale.
    #[test]
    fn the_maps_keep_their_text_inside_and_draw_axes_cell_and_base_where_they_are() {
        use crate::reach::map::tests::texts_inside_the_view_box;
        let cell = Cell::default();
        let robot = robot_for_cell(&cell).unwrap();
        for (grid, bar) in [
            ("x=-0.2:1.0:0.1,y=-0.6:0.6:0.1", Some(3)),
            ("x=0.45:0.65:0.1,y=0:0:1", None),
        ] {
            let (x, y) = parse_grid(grid).unwrap();
            let spec = SweepSpec { x, y, bar };
            let options = ReachOptions {
                cycle_time: Some(crate::feasibility::TaskCosts::Moves),
                ..ReachOptions::default()
            };
            let result = sweep(&cell, &robot, &spec, &options, &|| {}).unwrap();
            for svg in [result.svg(), result.cycle_time_svg()] {
                let texts = texts_inside_the_view_box(&svg);
                for name in ["x [m], robot base frame", "y [m]"] {
                    assert!(texts.iter().any(|t| t == name), "{name}: {texts:?}");
                }
                assert!(texts
                    .iter()
                    .any(|t| t.contains("orange ring: the layout as given")));
                // the squares: grid point k's centre is where the ticks put its x and y
                let squares = placed(&svg, "layout", "x", "y");
                assert_eq!(squares.len(), result.points.len());
                let side = attr(&svg[svg.find("class=\"layout\"").unwrap()..], "width");
                let column = |v: f64| {
                    let (i, p) = result
                        .points
                        .iter()
                        .enumerate()
                        .min_by(|a, b| (a.1.x - v).abs().total_cmp(&(b.1.x - v).abs()))
                        .unwrap();
                    squares[i].0 + side / 2.0 + (v - p.x) / spec.x.step * side
                };
                assert!(placed(&svg, "tick-label", "x", "data-value").len() >= 3);
                let x_ticks: Vec<&str> = svg
                    .match_indices("data-axis=\"x\"")
                    .map(|(i, _)| &svg[i..i + svg[i..].find('>').unwrap()])
                    .collect();
                assert!(!x_ticks.is_empty());
                for tag in x_ticks {
                    let (px, v) = (attr(tag, "x"), attr(tag, "data-value"));
                    assert!((v * 10.0 - (v * 10.0).round()).abs() < 1e-9, "round: {v}");
                    assert!(
                        (px - column(v)).abs() < 0.11,
                        "tick {v} at {px}, not {}",
                        column(v)
                    );
                }
                // the bars as given: three, bar 3 at its place; the ring where the sweep starts
                let bars = placed(&svg, "bar-as-given", "cx", "cy");
                assert_eq!(bars.len(), 3);
                let ring = placed(&svg, "as-given", "data-x", "data-y")[0];
                let want = match bar {
                    Some(b) => {
                        let p = cell.bars[usize::from(b) - 1].position;
                        (p[0], p[1])
                    }
                    None => (cell.bars[1].position[0], cell.bars[1].position[1]),
                };
                assert!((ring.0 - want.0).abs() < 1e-12 && (ring.1 - want.1).abs() < 1e-12);
                let at = placed(&svg, "as-given", "cx", "cy")[0];
                assert!((at.0 - column(want.0)).abs() < 0.11, "{at:?}");
                assert!(svg.contains("class=\"table-outline\""));
                assert!(svg.contains("class=\"robot-base\""));
                let base_on_map = x.min <= 0.0 && bar.is_some();
                assert_eq!(
                    !texts
                        .iter()
                        .any(|t| t.contains("robot base (x 0, y 0) lies off the map")),
                    base_on_map,
                    "{grid}"
                );
                // no red or green: the scale is viridis
                assert!(svg.matches("class=\"scale\"").count() == 50);
                assert!(!svg.contains("rgb(205,70,60)"), "the old red is gone");
            }
        }
    }

    #[test]
    fn the_row_sweep_moves_the_table_with_the_bars() {
        let cell = Cell::default();
        let (x, y) = parse_grid("x=0.6:0.6:1,y=0.1:0.1:1").unwrap();
        let spec = SweepSpec { x, y, bar: None };
        let c = spec.layout(&cell, 0.6, 0.1);
        assert!((c.bars[1].position[0] - 0.6).abs() < 1e-12);
        assert!((c.bars[0].position[1] - (-0.1)).abs() < 1e-12);
        assert!((c.table.center[0] - 0.65).abs() < 1e-12);
    }
}
