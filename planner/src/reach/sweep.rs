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

use super::{check_layout, ReachError, ReachOptions};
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
    /// The bar to move (1 … 3); `None` moves the whole row and the table with it, keeping the
    /// row's centre (mean of the bars' positions) at the grid point.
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

    /// The layout at grid point (x, y).
    pub fn layout(&self, cell: &Cell, x: f64, y: f64) -> Cell {
        let mut c = cell.clone();
        match self.bar {
            Some(b) => {
                let bar = &mut c.bars[usize::from(b) - 1];
                bar.position[0] = x;
                bar.position[1] = y;
            }
            None => {
                let n = c.bars.len().max(1) as f64;
                let cx = c.bars.iter().map(|b| b.position[0]).sum::<f64>() / n;
                let cy = c.bars.iter().map(|b| b.position[1]).sum::<f64>() / n;
                let (dx, dy) = (x - cx, y - cy);
                for b in &mut c.bars {
                    b.position[0] += dx;
                    b.position[1] += dy;
                }
                c.table.center[0] += dx;
                c.table.center[1] += dy;
            }
        }
        c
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
    /// The first failure, as text.
    pub reason: Option<String>,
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
    spec.validate()?;
    let start = Instant::now();
    let (nx, ny) = (spec.x.count(), spec.y.count());
    let points: Vec<SweepPoint> = (0..nx * ny)
        .into_par_iter()
        .map(|k| {
            let (x, y) = (spec.x.value(k % nx), spec.y.value(k / nx));
            let layout = spec.layout(cell, x, y);
            let r = check_layout(&layout, robot, options);
            progress();
            let cycle = r.cycle_time.as_ref();
            SweepPoint {
                x,
                y,
                workable: r.workable,
                worst_limit_margin: r.worst_limit_margin(),
                cycle_time: cycle.and_then(|c| c.seconds()),
                moves: cycle.and_then(|c| c.predicted.as_ref()).map(|p| p.moves),
                cycle_time_error: cycle.and_then(|c| c.error.clone()),
                reason: r.reason_text,
            }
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
    })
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
                (Some(r), _) => r.clone(),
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

    /// The grid's first and last x and y values beside a map drawn from (`left`, `top`) to
    /// (`x_end`, `y_end`).
    fn axis_labels(&self, out: &mut String, (left, top): (f64, f64), (x_end, y_end): (f64, f64)) {
        let _ = writeln!(
            out,
            "<text x=\"{left}\" y=\"{:.0}\">x {:.3} m</text><text x=\"{x_end:.0}\" y=\"{:.0}\" text-anchor=\"end\">x {:.3} m</text>",
            y_end + 15.0,
            self.spec.x.min,
            y_end + 15.0,
            self.spec.x.value(self.nx - 1)
        );
        let _ = writeln!(
            out,
            "<text x=\"{:.0}\" y=\"{y_end:.0}\" text-anchor=\"end\">y {:.3}</text><text x=\"{:.0}\" y=\"{:.0}\" text-anchor=\"end\">y {:.3}</text>",
            left - 4.0,
            self.spec.y.min,
            left - 4.0,
            top + 10.0,
            self.spec.y.value(self.ny - 1)
        );
    }

    /// The SVG heat map: one square per layout, x to the right, y up (the base frame seen from
    /// above); workable layouts green, darker with a smaller margin to the joint limits,
    /// unworkable ones red, invalid layouts grey. The robot base is marked when on the map.
    pub fn svg(&self) -> String {
        let cell = 24.0_f64.min(640.0 / self.nx.max(self.ny) as f64).max(2.0);
        let (left, top, right, bottom) = (60.0, 40.0, 20.0, 50.0);
        let w = left + right + cell * self.nx as f64;
        let h = top + bottom + cell * self.ny as f64;
        let what = match self.spec.bar {
            Some(b) => format!("bar {b}"),
            None => "the row of bars".to_owned(),
        };
        let mut out = String::new();
        let _ = writeln!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"sans-serif\" font-size=\"11\">"
        );
        let _ = writeln!(
            out,
            "<text x=\"{left}\" y=\"18\" font-size=\"13\">Where {what} may stand: {} of {} layouts workable</text>",
            self.workable,
            self.points.len()
        );
        let best = self
            .points
            .iter()
            .filter_map(|p| p.worst_limit_margin)
            .fold(1e-9, f64::max);
        for (k, p) in self.points.iter().enumerate() {
            let (i, j) = (k as u64 % self.nx, k as u64 / self.nx);
            let x = left + cell * i as f64;
            let y = top + cell * (self.ny - 1 - j) as f64;
            let fill = if p.workable {
                let f = p.worst_limit_margin.unwrap_or(0.0) / best;
                let g = (110.0 + 110.0 * f.clamp(0.0, 1.0)) as u8;
                format!("rgb(40,{g},70)")
            } else if p
                .reason
                .as_deref()
                .is_some_and(|r| r.starts_with("invalid layout"))
            {
                "rgb(180,180,180)".to_owned()
            } else {
                "rgb(205,70,60)".to_owned()
            };
            let _ = writeln!(
                out,
                "<rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{cell:.1}\" height=\"{cell:.1}\" fill=\"{fill}\"><title>x {:.3} m, y {:.3} m: {}</title></rect>",
                p.x,
                p.y,
                p.reason.as_deref().unwrap_or("workable").replace('&', "&amp;").replace('<', "&lt;")
            );
        }
        let x_end = left + cell * self.nx as f64;
        let y_end = top + cell * self.ny as f64;
        self.axis_labels(&mut out, (left, top), (x_end, y_end));
        let _ = writeln!(
            out,
            "<text x=\"{left}\" y=\"{:.0}\">green: workable (brighter = more margin to the joint limits) · red: unworkable · grey: invalid layout</text>",
            h - 10.0
        );
        out.push_str("</svg>\n");
        out
    }
}

/// A colour of the viridis scale at `t` ∈ [0, 1] (dark purple … yellow), as `rgb(r,g,b)`.
fn viridis(t: f64) -> String {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let k = STOPS
        .windows(2)
        .position(|w| t <= w[1].0)
        .unwrap_or(STOPS.len() - 2);
    let ((t0, c0), (t1, c1)) = (STOPS[k], STOPS[k + 1]);
    let f = (t - t0) / (t1 - t0);
    let c: [u8; 3] = std::array::from_fn(|i| (c0[i] + f * (c1[i] - c0[i])).round() as u8);
    format!("rgb({},{},{})", c[0], c[1], c[2])
}

fn xml_text(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;")
}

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
            "rgb(0,0,0)".to_owned(),
            format!(
                "workable, no cycle time: {}",
                p.cycle_time_error.as_deref().unwrap_or("not predicted")
            ),
        ),
        (false, _) => (
            if p.reason
                .as_deref()
                .is_some_and(|r| r.starts_with("invalid layout"))
            {
                "rgb(170,170,170)".to_owned()
            } else {
                "rgb(225,225,225)".to_owned()
            },
            p.reason.clone().unwrap_or_default(),
        ),
    }
}

/// The cycle-time map's colour scale at (`bx`, `top`), `bh` high; with a (fastest, slowest)
/// range, five labelled ticks.
fn cycle_time_scale(out: &mut String, (bx, top, bh): (f64, f64, f64), ticks: Option<(f64, f64)>) {
    let _ = writeln!(
        out,
        "<text x=\"{bx:.0}\" y=\"{:.0}\">cycle time</text>",
        top - 4.0
    );
    for s in 0..50 {
        let f = f64::from(s) / 49.0;
        let _ = writeln!(
            out,
            "<rect x=\"{bx:.0}\" y=\"{:.1}\" width=\"16\" height=\"{:.2}\" fill=\"{}\"/>",
            top + 4.0 + bh * f64::from(s) / 50.0,
            bh / 50.0 + 0.3,
            viridis(1.0 - f)
        );
    }
    if let Some((lo, hi)) = ticks {
        for tick in 0..5 {
            let f = f64::from(tick) / 4.0;
            let _ = writeln!(
                out,
                "<text x=\"{:.0}\" y=\"{:.1}\">{:.2} s</text>",
                bx + 20.0,
                top + 8.0 + bh * f,
                lo + f * (hi - lo)
            );
        }
    }
}

impl SweepResult {
    /// The cycle-time heat map (with [`ReachOptions::cycle_time`]): one square per layout as in
    /// [`SweepResult::svg`], workable layouts coloured by their predicted cycle time on the
    /// viridis scale (yellow the fastest, dark purple the slowest, with the scale drawn at the
    /// right), unworkable layouts light grey, invalid ones mid grey, workable ones without a
    /// prediction black; the fastest layout framed in red.
    pub fn cycle_time_svg(&self) -> String {
        let cell = 24.0_f64.min(640.0 / self.nx.max(self.ny) as f64).max(2.0);
        let (left, top, right, bottom) = (60.0, 56.0, 110.0, 82.0);
        let (map_w, map_h) = (cell * self.nx as f64, cell * self.ny as f64);
        let w = left + right + map_w;
        let h = top + bottom + map_h.max(160.0);
        let what = match self.spec.bar {
            Some(b) => format!("bar {b}"),
            None => "the row of bars".to_owned(),
        };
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
        let mut out = String::new();
        let _ = writeln!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"sans-serif\" font-size=\"11\">"
        );
        let headline = match fastest {
            Some(p) => format!(
                "fastest {:.3} s at x {:.3} m, y {:.3} m",
                p.cycle_time.unwrap_or(f64::NAN),
                p.x,
                p.y
            ),
            None => "no workable layout".to_owned(),
        };
        let _ = writeln!(
            out,
            "<text x=\"{left}\" y=\"17\" font-size=\"13\">Predicted cycle time where {what} may stand: {headline}</text>"
        );
        let _ = writeln!(
            out,
            "<text x=\"{left}\" y=\"33\">the {plan}, as tamp plan times it (blended timing)</text>"
        );
        for (k, p) in self.points.iter().enumerate() {
            let (i, j) = (k as u64 % self.nx, k as u64 / self.nx);
            let x = left + cell * i as f64;
            let y = top + cell * (self.ny - 1 - j) as f64;
            let (fill, label) = cycle_time_square(p, &scale);
            let _ = writeln!(
                out,
                "<rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{cell:.1}\" height=\"{cell:.1}\" fill=\"{fill}\"><title>x {:.3} m, y {:.3} m: {}</title></rect>",
                p.x,
                p.y,
                xml_text(&label)
            );
        }
        if let Some(k) = fastest.and_then(|f| self.points.iter().position(|p| std::ptr::eq(p, f))) {
            let (i, j) = (k as u64 % self.nx, k as u64 / self.nx);
            let x = left + cell * i as f64;
            let y = top + cell * (self.ny - 1 - j) as f64;
            let _ = writeln!(
                out,
                "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"rgb(220,0,0)\" stroke-width=\"2\"><title>fastest</title></rect>",
                x - 1.0,
                y - 1.0,
                cell + 2.0,
                cell + 2.0
            );
        }
        let (x_end, y_end) = (left + map_w, top + map_h);
        self.axis_labels(&mut out, (left, top), (x_end, y_end));
        // The scale: a bar of 50 steps, fastest at the top, with five labelled ticks.
        let (bx, bh) = (x_end + 20.0, map_h.max(160.0) - 20.0);
        let ticks = fastest.map(|_| (lo, hi));
        cycle_time_scale(&mut out, (bx, top, bh), ticks);
        for (k, line) in [
            "colour: the cycle time of a workable layout (yellow = fastest, framed in red)",
            "light grey: unworkable · mid grey: invalid layout · black: workable, not timed",
            "hover a square for its figures (the reason, where unworkable)",
        ]
        .iter()
        .enumerate()
        {
            let _ = writeln!(
                out,
                "<text x=\"{left}\" y=\"{:.0}\">{line}</text>",
                h - 42.0 + 16.0 * k as f64
            );
        }
        out.push_str("</svg>\n");
        out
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
                .then(|| "bar 1, approach: unreachable".to_owned()),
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
