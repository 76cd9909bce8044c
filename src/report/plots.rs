//! SVG plots: for each joint, its position, velocity and acceleration against time, with the
//! limits drawn as dashed red lines and the gripper events as thin grey lines.

use std::fmt::Write as _;

use super::{esc, ReportInput, ReportOptions};

const W: f64 = 300.0;
const H: f64 = 150.0;
const LEFT: f64 = 46.0;
const RIGHT: f64 = 8.0;
const TOP: f64 = 18.0;
const BOTTOM: f64 = 22.0;

/// Which quantity a plot shows.
#[derive(Clone, Copy)]
enum Quantity {
    Position,
    Velocity,
    Acceleration,
}

impl Quantity {
    fn name(self) -> &'static str {
        match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
        }
    }
    fn unit(self) -> &'static str {
        match self {
            Quantity::Position => "rad",
            Quantity::Velocity => "rad/s",
            Quantity::Acceleration => "rad/s²",
        }
    }
}

/// A short label for a value on an axis.
fn tick(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else if v.abs() >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

/// One plot as an SVG element.
fn plot(input: &ReportInput, joint: usize, q: Quantity, max_points: usize) -> String {
    let s = &input.samples;
    let value = |i: usize| match q {
        Quantity::Position => s[i].positions[joint],
        Quantity::Velocity => s[i].velocities[joint],
        Quantity::Acceleration => s[i].accelerations[joint],
    };
    let l = &input.limits;
    let limits: [f64; 2] = match q {
        Quantity::Position => [l.lower[joint], l.upper[joint]],
        Quantity::Velocity => [-l.max_velocity[joint], l.max_velocity[joint]],
        Quantity::Acceleration => [-l.max_acceleration[joint], l.max_acceleration[joint]],
    };
    let (mut lo, mut hi) = (limits[0], limits[1]);
    for i in 0..s.len() {
        let v = value(i);
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    let pad = 0.05 * (hi - lo).max(1e-9);
    let (lo, hi) = (lo - pad, hi + pad);
    let t_end = input.duration().max(1e-9);
    let x = |t: f64| LEFT + (W - LEFT - RIGHT) * t / t_end;
    let y = |v: f64| TOP + (H - TOP - BOTTOM) * (hi - v) / (hi - lo);
    let name = input
        .joint_names
        .get(joint)
        .cloned()
        .unwrap_or_else(|| format!("A{}", joint + 1));
    let mut out = String::new();
    let _ = write!(
        out,
        "<svg class=\"plot\" data-joint=\"{joint}\" data-quantity=\"{}\" viewBox=\"0 0 {W} {H}\" \
         width=\"{W}\" height=\"{H}\" role=\"img\" aria-label=\"{} {} against time\">",
        q.name(),
        esc(&name),
        q.name()
    );
    let _ = write!(
        out,
        "<rect x=\"{LEFT}\" y=\"{TOP}\" width=\"{:.1}\" height=\"{:.1}\" class=\"frame\"/>",
        W - LEFT - RIGHT,
        H - TOP - BOTTOM
    );
    let _ = write!(
        out,
        "<text x=\"{LEFT}\" y=\"12\" class=\"title\">{} {} [{}]</text>",
        esc(&name),
        q.name(),
        q.unit()
    );
    for e in &input.events {
        let _ = write!(
            out,
            "<line x1=\"{0:.1}\" x2=\"{0:.1}\" y1=\"{TOP}\" y2=\"{1:.1}\" class=\"event\"><title>{2}</title></line>",
            x(e.time),
            H - BOTTOM,
            esc(&e.label)
        );
    }
    for lim in limits {
        let _ = write!(
            out,
            "<line x1=\"{LEFT}\" x2=\"{:.1}\" y1=\"{2:.1}\" y2=\"{2:.1}\" class=\"limit\"><title>limit {}</title></line>",
            W - RIGHT,
            tick(lim),
            y(lim)
        );
    }
    if lo < 0.0 && hi > 0.0 {
        let _ = write!(
            out,
            "<line x1=\"{LEFT}\" x2=\"{:.1}\" y1=\"{1:.1}\" y2=\"{1:.1}\" class=\"zero\"/>",
            W - RIGHT,
            y(0.0)
        );
    }
    // Axis labels: the limits and the time range.
    for v in [hi - pad, lo + pad] {
        let _ = write!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" class=\"tick\" text-anchor=\"end\">{}</text>",
            LEFT - 3.0,
            y(v) + 3.0,
            tick(v)
        );
    }
    let _ = write!(
        out,
        "<text x=\"{LEFT}\" y=\"{:.1}\" class=\"tick\">0 s</text><text x=\"{:.1}\" y=\"{:.1}\" class=\"tick\" text-anchor=\"end\">{:.2} s</text>",
        H - 6.0,
        W - RIGHT,
        H - 6.0,
        t_end
    );
    let step = s.len().div_ceil(max_points.max(2)).max(1);
    out.push_str("<polyline class=\"line\" points=\"");
    let mut i = 0;
    while i < s.len() {
        let _ = write!(out, "{:.1},{:.1} ", x(s[i].time), y(value(i)));
        if i + 1 < s.len() && i + step >= s.len() {
            i = s.len() - 1;
        } else {
            i += step;
        }
    }
    out.push_str("\"/>");
    let _ = write!(
        out,
        "<line class=\"cursor\" x1=\"{LEFT}\" x2=\"{LEFT}\" y1=\"{TOP}\" y2=\"{:.1}\"/></svg>",
        H - BOTTOM
    );
    out
}

/// Every plot: one row per joint, columns position, velocity, acceleration.
pub(super) fn render(input: &ReportInput, options: &ReportOptions) -> String {
    let mut out = String::from("<div class=\"plots\">\n");
    if input.samples.is_empty() {
        out.push_str("<p>No samples.</p></div>\n");
        return out;
    }
    let _ = writeln!(
        out,
        "<div class=\"plot-area\" data-left=\"{LEFT}\" data-right=\"{:.1}\" data-duration=\"{}\">",
        W - RIGHT,
        input.duration()
    );
    for j in 0..6 {
        out.push_str("<div class=\"row\">");
        for q in [
            Quantity::Position,
            Quantity::Velocity,
            Quantity::Acceleration,
        ] {
            out.push_str(&plot(input, j, q, options.max_plot_points));
        }
        out.push_str("</div>\n");
    }
    out.push_str("</div>\n</div>\n");
    out
}
