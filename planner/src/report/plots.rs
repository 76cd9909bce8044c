//! SVG plots: for each joint, its position, velocity, acceleration and jerk against time, with
//! the limits drawn as dashed red lines and the gripper events as thin grey lines.
//!
//! Each line is thinned to at most [`ReportInput::max_plot_points`] points by [`thin`]: the
//! samples are cut into buckets and each bucket keeps its first, last, lowest and highest sample,
//! so that the drawn peaks are the samples' own (a stride would step over a short jerk pulse).
//! Every plot carries its value range as `data-y-min` / `data-y-max`, for readers of the SVG.

use std::fmt::Write as _;

use robots::JointLimits;

use super::{esc, r6, JerkSource, ReportInput, Sample};

const W: f64 = 300.0;
const H: f64 = 150.0;
const LEFT: f64 = 46.0;
const RIGHT: f64 = 8.0;
const TOP: f64 = 18.0;
const BOTTOM: f64 = 22.0;

/// Which quantity a plot shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Quantity {
    Position,
    Velocity,
    Acceleration,
    Jerk,
}

impl Quantity {
    /// The plot columns (and the peak table's), in order.
    pub(super) const ALL: [Quantity; 4] = [
        Quantity::Position,
        Quantity::Velocity,
        Quantity::Acceleration,
        Quantity::Jerk,
    ];

    pub(super) fn name(self) -> &'static str {
        match self {
            Quantity::Position => "position",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
            Quantity::Jerk => "jerk",
        }
    }

    pub(super) fn unit(self) -> &'static str {
        match self {
            Quantity::Position => "rad",
            Quantity::Velocity => "rad/s",
            Quantity::Acceleration => "rad/s²",
            Quantity::Jerk => "rad/s³",
        }
    }

    /// The unit in degrees (the page's default; `unit` on the rad toggle).
    pub(super) fn unit_deg(self) -> &'static str {
        match self {
            Quantity::Position => "°",
            Quantity::Velocity => "°/s",
            Quantity::Acceleration => "°/s²",
            Quantity::Jerk => "°/s³",
        }
    }

    /// The value of `joint` at sample `s`.
    pub(super) fn value(self, s: &Sample, joint: usize) -> f64 {
        match self {
            Quantity::Position => s.positions[joint],
            Quantity::Velocity => s.velocities[joint],
            Quantity::Acceleration => s.accelerations[joint],
            Quantity::Jerk => s.jerks[joint],
        }
    }

    /// The lower and upper limit of `joint`.
    pub(super) fn limits(self, l: &JointLimits, joint: usize) -> [f64; 2] {
        match self {
            Quantity::Position => [l.lower[joint], l.upper[joint]],
            Quantity::Velocity => [-l.max_velocity[joint], l.max_velocity[joint]],
            Quantity::Acceleration => [-l.max_acceleration[joint], l.max_acceleration[joint]],
            Quantity::Jerk => [-l.max_jerk[joint], l.max_jerk[joint]],
        }
    }

    /// What the plot says after its unit (where jerks that were not reported come from).
    pub(super) fn note(self, source: JerkSource) -> &'static str {
        match (self, source) {
            (Quantity::Jerk, JerkSource::Differenced) => " (Δa/Δt)",
            _ => "",
        }
    }
}

/// Most gripper events drawn as lines of their own, each named on hover; more are drawn as one
/// path (a long plan's hundreds of events, in each of 25 plots, would make the page slow to
/// open), named in the task sequence and the 3D view.
const MAX_NAMED_EVENTS: usize = 100;

/// The gripper events' vertical lines of a plot whose time axis is `x`.
fn event_marks(input: &ReportInput, x: &dyn Fn(f64) -> f64) -> String {
    let mut out = String::new();
    if input.events.len() <= MAX_NAMED_EVENTS {
        for e in &input.events {
            let _ = write!(
                out,
                "<line x1=\"{0:.1}\" x2=\"{0:.1}\" y1=\"{TOP}\" y2=\"{1:.1}\" class=\"event\"><title>{2}</title></line>",
                x(e.time),
                H - BOTTOM,
                esc(&e.label)
            );
        }
        return out;
    }
    let _ = write!(out, "<path class=\"event\" d=\"");
    for (i, e) in input.events.iter().enumerate() {
        let sep = if i == 0 { "" } else { " " };
        let _ = write!(out, "{sep}M{:.1} {TOP}V{:.1}", x(e.time), H - BOTTOM);
    }
    let _ = write!(
        out,
        "\"><title>{} gripper events (named in the task sequence)</title></path>",
        input.events.len()
    );
    out
}

/// The indices of the samples drawn of a line of `n` samples whose value at `i` is `value(i)`:
/// all of them when they are at most `max_points` (taken as at least 8); otherwise, in
/// `max_points / 4` buckets of consecutive samples, each bucket's first, last, lowest and
/// highest (finite values), in order and without repeats. The first and the last sample are
/// always drawn, and so are the highest and lowest.
pub(super) fn thin(n: usize, max_points: usize, value: impl Fn(usize) -> f64) -> Vec<usize> {
    let max_points = max_points.max(8);
    if n <= max_points {
        return (0..n).collect();
    }
    let buckets = max_points / 4;
    let mut out = Vec::with_capacity(4 * buckets);
    for b in 0..buckets {
        let (start, end) = (b * n / buckets, (b + 1) * n / buckets);
        if start >= end {
            continue;
        }
        let mut low: Option<(usize, f64)> = None;
        let mut high: Option<(usize, f64)> = None;
        for i in start..end {
            let v = value(i);
            if !v.is_finite() {
                continue;
            }
            if low.is_none_or(|(_, l)| v < l) {
                low = Some((i, v));
            }
            if high.is_none_or(|(_, h)| v > h) {
                high = Some((i, v));
            }
        }
        let mut keep = [start, end - 1, start, start];
        if let (Some((l, _)), Some((h, _))) = (low, high) {
            keep[2] = l;
            keep[3] = h;
        }
        keep.sort_unstable();
        for i in keep {
            if out.last() != Some(&i) {
                out.push(i);
            }
        }
    }
    out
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

/// The start of a plot: the SVG element with the `data` attributes and `label` (escaped
/// already), its frame and its `title` (escaped already).
fn open_plot(id: &str, data: &str, label: &str, title: &str) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "<svg class=\"plot\" {data} viewBox=\"0 0 {W} {H}\" width=\"{W}\" height=\"{H}\" \
         role=\"img\" aria-label=\"{label}\">"
    );
    let _ = write!(
        out,
        "<rect x=\"{LEFT}\" y=\"{TOP}\" width=\"{:.1}\" height=\"{:.1}\" class=\"frame\"/>",
        W - LEFT - RIGHT,
        H - TOP - BOTTOM
    );
    let _ = write!(
        out,
        "<text x=\"{LEFT}\" y=\"12\" class=\"title\">{title}</text>"
    );
    // What the time zoom moves: drawn in the full time range, scaled along x by the page's
    // script, clipped to the frame.
    let _ = write!(
        out,
        "<clipPath id=\"{id}\"><rect x=\"{LEFT}\" y=\"{TOP}\" width=\"{:.1}\" height=\"{:.1}\"/></clipPath><g clip-path=\"url(#{id})\"><g class=\"zoom\">",
        W - LEFT - RIGHT,
        H - TOP - BOTTOM
    );
    out
}

/// Round values from `lo` to `hi`, at most about `most` of them: a step of 1, 2 or 5 times a
/// power of ten.
pub(super) fn nice_ticks(lo: f64, hi: f64, most: f64) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Vec::new();
    }
    let raw = (hi - lo) / most.max(1.0);
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|st| *st >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * p);
    let (first, last) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            if v.abs() < 1e-12 * step.max(1.0) {
                0.0
            } else {
                v
            }
        })
        .collect()
}

/// Value ticks of a plot from `lo` to `hi` (its units), shown in `scale` × those units
/// (180/π for degrees), as a group of class `class`: a grid line and a label each.
fn value_ticks(lo: f64, hi: f64, scale: f64, class: &str, y: impl Fn(f64) -> f64) -> String {
    let mut out = format!("<g class=\"yticks {class}\">");
    for v in nice_ticks(lo * scale, hi * scale, 5.0) {
        let row = y(v / scale);
        let _ = write!(
            out,
            "<line class=\"grid\" x1=\"{LEFT}\" x2=\"{:.1}\" y1=\"{row:.1}\" y2=\"{row:.1}\"/><text x=\"{:.1}\" y=\"{:.1}\" class=\"tick\" text-anchor=\"end\" data-value=\"{v}\">{}</text>",
            W - RIGHT,
            LEFT - 3.0,
            row + 3.0,
            tick(v)
        );
    }
    out.push_str("</g>");
    out
}

/// The end of a plot: the line of `value` over the samples (thinned; NaN left out), the end
/// of the zoomed group, the value ticks (`yticks`, rendered already), the time ticks (rebuilt
/// by the page's script when the time range is zoomed) and the replay cursor; closes the SVG.
fn finish_plot(
    out: &mut String,
    input: &ReportInput,
    yticks: &str,
    value: impl Fn(usize) -> f64,
    x: impl Fn(f64) -> f64,
    y: impl Fn(f64) -> f64,
) {
    let s = &input.samples;
    out.push_str("<polyline class=\"line\" points=\"");
    for i in thin(s.len(), input.max_plot_points, &value) {
        // A NaN would void the whole line.
        if value(i).is_finite() && s[i].time.is_finite() {
            let _ = write!(out, "{:.1},{:.1} ", x(s[i].time), y(value(i)));
        }
    }
    out.push_str("\"/></g></g>");
    out.push_str(yticks);
    out.push_str(&time_ticks(0.0, input.duration().max(1e-9), x));
    let _ = write!(
        out,
        "<line class=\"cursor\" x1=\"{LEFT}\" x2=\"{LEFT}\" y1=\"{TOP}\" y2=\"{:.1}\"/></svg>",
        H - BOTTOM
    );
}

/// The time ticks of the range `t0` … `t1` \[s\] mapped by `x`: tick marks and labels in s
/// (the page's script draws the same for a zoomed range).
fn time_ticks(t0: f64, t1: f64, x: impl Fn(f64) -> f64) -> String {
    let mut out = String::from("<g class=\"xticks\">");
    for t in nice_ticks(t0, t1, 5.0) {
        let col = x(t);
        let _ = write!(
            out,
            "<line class=\"tickmark\" x1=\"{col:.1}\" x2=\"{col:.1}\" y1=\"{:.1}\" y2=\"{:.1}\"/><text x=\"{col:.1}\" y=\"{:.1}\" class=\"tick\" text-anchor=\"middle\" data-value=\"{t}\">{}</text>",
            H - BOTTOM,
            H - BOTTOM + 3.0,
            H - BOTTOM + 12.0,
            tick(t)
        );
    }
    let _ = write!(
        out,
        "</g><text x=\"{:.1}\" y=\"{:.1}\" class=\"tick\" text-anchor=\"end\">t [s]</text>",
        W - RIGHT,
        H - 2.0
    );
    out
}

/// One plot as an SVG element.
fn plot(input: &ReportInput, joint: usize, q: Quantity) -> String {
    let s = &input.samples;
    let value = |i: usize| q.value(&s[i], joint);
    let limits = q.limits(&input.limits, joint);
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
    let name = input.joint_name(joint);
    let mut out = open_plot(
        &format!("clip-{joint}-{}", q.name()),
        &format!(
            "data-joint=\"{joint}\" data-quantity=\"{}\" data-y-min=\"{}\" data-y-max=\"{}\"",
            q.name(),
            r6(lo),
            r6(hi)
        ),
        &format!(
            "{} {}{} against time",
            esc(&name),
            q.name(),
            q.note(input.jerk_source)
        ),
        &format!(
            "<tspan class=\"deg\">{0} {1} [{2}]{4}</tspan><tspan class=\"rad\">{0} {1} [{3}]{4}</tspan>",
            esc(&name),
            q.name(),
            q.unit_deg(),
            q.unit(),
            q.note(input.jerk_source)
        ),
    );
    out.push_str(&event_marks(input, &x));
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
    let yticks = value_ticks(lo, hi, 180.0 / std::f64::consts::PI, "deg", y)
        + &value_ticks(lo, hi, 1.0, "rad", y);
    finish_plot(&mut out, input, &yticks, value, x, y);
    out
}

/// The TCP's speed against time, with each reduced-speed zone's limit drawn and the times the
/// TCP is inside a zone shaded.
fn tcp_plot(input: &ReportInput) -> String {
    let s = &input.samples;
    let speed = |i: usize| input.tcp.get(i).map_or(f64::NAN, |t| t.1);
    let hi = (0..s.len())
        .map(speed)
        .filter(|v| v.is_finite())
        .chain(input.zones.iter().map(|z| z.max_speed))
        .fold(0.0, f64::max)
        .max(1e-3)
        * 1.05;
    let t_end = input.duration().max(1e-9);
    let x = |t: f64| LEFT + (W - LEFT - RIGHT) * t / t_end;
    let y = |v: f64| TOP + (H - TOP - BOTTOM) * (hi - v) / hi;
    let mut out = open_plot(
        "clip-tcp",
        &format!(
            "data-quantity=\"tcp-speed\" data-y-min=\"0\" data-y-max=\"{}\"",
            r6(hi)
        ),
        "TCP speed against time",
        "TCP speed [m/s]",
    );
    // the stretches of time with the TCP in a zone
    let inside = |i: usize| {
        input.tcp.get(i).is_some_and(|(p, _)| {
            input
                .zones
                .iter()
                .any(|z| (0..3).all(|k| z.min[k] <= p[k] && p[k] <= z.max[k]))
        })
    };
    let mut i = 0;
    while i < s.len() {
        if !inside(i) {
            i += 1;
            continue;
        }
        let from = i;
        while i + 1 < s.len() && inside(i + 1) {
            i += 1;
        }
        let _ = write!(
            out,
            "<rect x=\"{:.1}\" y=\"{TOP}\" width=\"{:.1}\" height=\"{:.1}\" class=\"inzone\"/>",
            x(s[from].time),
            (x(s[i].time) - x(s[from].time)).max(0.5),
            H - TOP - BOTTOM
        );
        i += 1;
    }
    for z in &input.zones {
        let _ = write!(
            out,
            "<line x1=\"{LEFT}\" x2=\"{:.1}\" y1=\"{2:.1}\" y2=\"{2:.1}\" class=\"limit\"><title>{1} ≤ {3} m/s</title></line>",
            W - RIGHT,
            esc(&z.name),
            y(z.max_speed),
            tick(z.max_speed)
        );
    }
    let yticks = value_ticks(0.0, hi, 1.0, "ms", y);
    finish_plot(&mut out, input, &yticks, speed, x, y);
    out
}

/// Every plot: one row per joint, columns position, velocity, acceleration, jerk; then the
/// TCP's speed.
pub(super) fn render(input: &ReportInput) -> String {
    let mut out = String::from("<div class=\"plots\">\n");
    if input.samples.is_empty() {
        out.push_str("<p>No samples.</p></div>\n");
        return out;
    }
    let _ = writeln!(
        out,
        "<div class=\"plot-area\" data-left=\"{LEFT}\" data-right=\"{:.1}\" data-bottom=\"{:.1}\" data-duration=\"{}\">",
        W - RIGHT,
        H - BOTTOM,
        input.duration()
    );
    for j in 0..6 {
        out.push_str("<div class=\"row\">");
        for q in Quantity::ALL {
            out.push_str(&plot(input, j, q));
        }
        out.push_str("</div>\n");
    }
    if input.tcp.len() == input.samples.len() {
        out.push_str("<div class=\"row\">");
        out.push_str(&tcp_plot(input));
        out.push_str("</div>\n");
    }
    out.push_str("</div>\n</div>\n");
    out
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::report::ReportOptions;
    use robots::Robot;

    /// The spike: joint 1's jerk at this sample is −1.5 × its limit.
    pub(crate) const SPIKE: usize = 7_777;

    /// 10 s at 1 ms (10,001 samples, beyond the 1,200 points a plot draws): each joint's jerk a
    /// sine of (0.3 + 0.1 j) × its limit, its acceleration another curve (so that the two
    /// cannot be confused), and joint 1's jerk one sample of −1.5 × its limit at [`SPIKE`].
    pub(crate) fn long_input() -> ReportInput {
        let robot = Robot::agilus();
        let l = robot.limits;
        let samples = (0..=10_000)
            .map(|i| {
                let t = 0.001 * i as f64;
                let mut s = Sample {
                    time: t,
                    positions: [0.0, -1.5, 1.5, 0.0, 1.0, 0.0],
                    velocities: [0.0; 6],
                    accelerations: [0.0; 6],
                    jerks: [0.0; 6],
                };
                for j in 0..6 {
                    let w = std::f64::consts::TAU * (j + 1) as f64 * t / 10.0;
                    s.positions[j] += 0.2 * w.sin();
                    s.velocities[j] = 0.5 * l.max_velocity[j] * w.cos();
                    s.accelerations[j] = 0.6 * l.max_acceleration[j] * (3.0 * w).cos();
                    s.jerks[j] = (0.3 + 0.1 * j as f64) * l.max_jerk[j] * (w + 0.3).sin();
                }
                if i == SPIKE {
                    s.jerks[1] = -1.5 * l.max_jerk[1];
                }
                s
            })
            .collect();
        ReportInput::new("long", &robot, samples, &ReportOptions::default())
    }

    /// Joint `joint`'s plot of `q` in `html`.
    fn svg<'a>(html: &'a str, joint: usize, q: &str) -> &'a str {
        let key = format!("<svg class=\"plot\" data-joint=\"{joint}\" data-quantity=\"{q}\"");
        let at = html
            .find(&key)
            .unwrap_or_else(|| panic!("no {q} plot of joint {joint}"));
        let end = at + html[at..].find("</svg>").expect("closed svg");
        &html[at..end]
    }

    /// The number in attribute `name` of the first tag of `text` that has it.
    pub(crate) fn attr(text: &str, name: &str) -> f64 {
        let key = format!(" {name}=\"");
        let at = text.find(&key).unwrap_or_else(|| panic!("no {name}")) + key.len();
        let len = text[at..].find('"').expect("closed attribute");
        text[at..at + len].parse().expect("a number")
    }

    /// The pixel row of value `v` in `svg`, from its value range and the plot frame.
    fn row_of(svg: &str, v: f64) -> f64 {
        let (lo, hi) = (attr(svg, "data-y-min"), attr(svg, "data-y-max"));
        TOP + (H - TOP - BOTTOM) * (hi - v) / (hi - lo)
    }

    fn line_points(svg: &str) -> Vec<(f64, f64)> {
        let at = svg
            .find("<polyline class=\"line\" points=\"")
            .expect("a line")
            + 31;
        let len = svg[at..].find('"').unwrap();
        svg[at..at + len]
            .split_whitespace()
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect()
    }

    fn limit_rows(svg: &str) -> Vec<f64> {
        svg.match_indices("<line x1=")
            .map(|(i, _)| &svg[i..i + svg[i..].find('>').unwrap()])
            .filter(|tag| tag.contains("class=\"limit\""))
            .map(|tag| attr(tag, "y1"))
            .collect()
    }

    #[test]
    fn the_tcp_speed_plot_draws_the_zones_limits_and_the_times_inside() {
        let mut input = long_input();
        let fastest = input.tcp.iter().map(|t| t.1).fold(0.0, f64::max);
        assert!(fastest > 0.0 && input.tcp.len() == input.samples.len());
        let plain = render(&input);
        let key = "<svg class=\"plot\" data-quantity=\"tcp-speed\"";
        let at = plain.find(key).expect("a TCP speed plot");
        let svg = &plain[at..at + plain[at..].find("</svg>").unwrap()];
        assert!(limit_rows(svg).is_empty() && !svg.contains("inzone"));
        // the line's top is the fastest sample
        let top = line_points(svg)
            .iter()
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min);
        assert!((top - row_of(svg, fastest)).abs() < 0.06, "{top}");
        // a zone around the TCP at one sample, at a third of the fastest speed
        let p = input.tcp[2_000].0;
        input.zones.push(crate::report::ZoneBox {
            name: "window".into(),
            min: [p[0] - 0.01, p[1] - 0.01, p[2] - 0.01],
            max: [p[0] + 0.01, p[1] + 0.01, p[2] + 0.01],
            max_speed: fastest / 3.0,
        });
        let zoned = render(&input);
        let at = zoned.find(key).unwrap();
        let svg = &zoned[at..at + zoned[at..].find("</svg>").unwrap()];
        let rows = limit_rows(svg);
        assert_eq!(rows.len(), 1);
        assert!((rows[0] - row_of(svg, fastest / 3.0)).abs() < 0.06);
        assert!(svg.contains("<title>window ≤"), "{svg:.300}");
        assert!(svg.matches("class=\"inzone\"").count() >= 1);
    }

    #[test]
    fn thinning_keeps_the_ends_and_every_buckets_extremes_within_the_budget() {
        // A rough deterministic signal with many local peaks.
        let n = 10_007;
        let v: Vec<f64> = (0..n)
            .map(|i| ((i * 7919) % 1013) as f64 - 0.3 * ((i * 104_729) % 257) as f64)
            .collect();
        for budget in [8, 100, 1200] {
            let kept = thin(n, budget, |i| v[i]);
            assert!(
                kept.len() <= budget && kept.len() > budget / 2,
                "{}",
                kept.len()
            );
            assert!(kept.windows(2).all(|w| w[0] < w[1]), "in order, no repeats");
            assert_eq!((kept[0], *kept.last().unwrap()), (0, n - 1));
            let buckets = budget / 4;
            for b in 0..buckets {
                let (start, end) = (b * n / buckets, (b + 1) * n / buckets);
                let slice = &v[start..end];
                let low = slice.iter().cloned().fold(f64::INFINITY, f64::min);
                let high = slice.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                let drawn: Vec<f64> = kept
                    .iter()
                    .filter(|&&i| (start..end).contains(&i))
                    .map(|&i| v[i])
                    .collect();
                assert!(drawn.contains(&low) && drawn.contains(&high), "bucket {b}");
            }
        }
        assert_eq!(thin(5, 1200, |i| v[i]), [0, 1, 2, 3, 4]);
        // A budget below 8 is taken as 8.
        assert_eq!(thin(8, 0, |i| v[i]), [0, 1, 2, 3, 4, 5, 6, 7]);
        assert!((5..=8).contains(&thin(20, 0, |i| v[i]).len()));
        // NaN never becomes a bucket's extreme.
        let kept = thin(1000, 40, |i| if i == 550 { f64::NAN } else { v[i] });
        assert!(!kept.contains(&550));
    }

    #[test]
    fn jerk_plots_draw_the_samples_extremes_and_their_limits_at_max_jerk() {
        let input = long_input();
        let html = render(&input);
        let l = &input.limits;
        for j in 0..6 {
            let svg = svg(&html, j, "jerk");
            assert!(svg.contains(&format!("{} jerk [rad/s³]</tspan>", input.joint_name(j))));
            let rows = limit_rows(svg);
            assert_eq!(rows.len(), 2, "joint {j}: two limit lines");
            assert!(
                (rows[0] - row_of(svg, -l.max_jerk[j])).abs() < 0.051,
                "{rows:?}"
            );
            assert!(
                (rows[1] - row_of(svg, l.max_jerk[j])).abs() < 0.051,
                "{rows:?}"
            );
            let line = line_points(svg);
            // Each of the 300 buckets draws its ends at least.
            assert!(line.len() <= input.max_plot_points && line.len() >= 600);
            assert_eq!(line[0].0, LEFT);
            assert_eq!(line.last().unwrap().0, W - RIGHT);
            let jerks = input.samples.iter().map(|s| s.jerks[j]);
            let high = jerks.clone().fold(f64::NEG_INFINITY, f64::max);
            let low = jerks.fold(f64::INFINITY, f64::min);
            let top = line.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            let bottom = line.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            assert!((top - row_of(svg, high)).abs() < 0.051, "joint {j}: {top}");
            assert!(
                (bottom - row_of(svg, low)).abs() < 0.051,
                "joint {j}: {bottom}"
            );
        }
        // Joint 1's spike beyond the limit widens its axis and is drawn below the lower limit.
        let spiked = svg(&html, 1, "jerk");
        assert!(attr(spiked, "data-y-min") < -1.5 * l.max_jerk[1]);
        let bottom = line_points(spiked).iter().map(|p| p.1).fold(0.0, f64::max);
        assert!(bottom > limit_rows(spiked)[0] + 5.0);
        // The other columns keep their own limits.
        for (q, lim) in [
            ("velocity", l.max_velocity[2]),
            ("acceleration", l.max_acceleration[2]),
        ] {
            let svg = svg(&html, 2, q);
            assert!((limit_rows(svg)[1] - row_of(svg, lim)).abs() < 0.051, "{q}");
        }
    }

    #[test]
    fn fewer_plot_points_asked_fewer_drawn_with_the_same_peaks() {
        let mut input = long_input();
        input.max_plot_points = 80;
        let html = render(&input);
        let svg = svg(&html, 1, "jerk");
        let line = line_points(svg);
        assert!(line.len() <= 80, "{}", line.len());
        let bottom = line.iter().map(|p| p.1).fold(0.0, f64::max);
        assert!((bottom - row_of(svg, -1.5 * input.limits.max_jerk[1])).abs() < 0.051);
    }

    #[test]
    fn a_nan_sample_is_left_out_of_the_line() {
        let mut input = long_input();
        let before = line_points(svg(&render(&input), 4, "jerk")).len();
        input.samples[0].jerks[4] = f64::NAN;
        let html = render(&input);
        assert!(!html.contains("NaN"));
        let line = line_points(svg(&html, 4, "jerk"));
        // The first sample (always drawn) is left out; its bucket draws another instead.
        assert!(line.len().abs_diff(before) <= 1, "{before} {}", line.len());
    }

    /// The `data-value` and attribute `coord` of every tick label inside the group opened by
    /// `group` in `svg`.
    fn ticks_of(svg: &str, group: &str, coord: &str) -> Vec<(f64, f64)> {
        let at = svg.find(group).unwrap_or_else(|| panic!("no {group}"));
        let g = &svg[at..at + svg[at..].find("</g>").unwrap()];
        g.match_indices("<text ")
            .map(|(i, _)| {
                let tag = &g[i..i + g[i..].find('>').unwrap()];
                (attr(tag, "data-value"), attr(tag, coord))
            })
            .collect()
    }

    /// Degrees by default with rad on the toggle: both titles, and value ticks at round
    /// numbers of each unit placed where those values are; time ticks at round seconds.
    #[test]
    fn ticks_are_round_in_degrees_and_rad_and_stand_at_their_values() {
        let input = long_input();
        let html = render(&input);
        for (j, q, deg) in [
            (0, "position", "°"),
            (3, "velocity", "°/s"),
            (1, "jerk", "°/s³"),
        ] {
            let svg = svg(&html, j, q);
            let name = input.joint_name(j);
            assert!(svg.contains(&format!("<tspan class=\"deg\">{name} {q} [{deg}]</tspan>")));
            assert!(svg.contains(&format!("<tspan class=\"rad\">{name} {q} [")));
            for (group, per_rad) in [
                ("<g class=\"yticks deg\">", 180.0 / std::f64::consts::PI),
                ("<g class=\"yticks rad\">", 1.0),
            ] {
                let ticks = ticks_of(svg, group, "y");
                assert!(ticks.len() >= 3, "{q} {group}: {ticks:?}");
                let step = ticks[1].0 - ticks[0].0;
                let mantissa = step / 10f64.powf(step.log10().floor());
                assert!(
                    [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-6),
                    "{q}: step {step}"
                );
                for (v, y) in ticks {
                    assert!(
                        (y - 3.0 - row_of(svg, v / per_rad)).abs() < 0.051,
                        "{q} {v}"
                    );
                }
            }
            let times = ticks_of(svg, "<g class=\"xticks\">", "x");
            assert_eq!(
                times.iter().map(|t| t.0).collect::<Vec<_>>(),
                [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
            );
            for (t, x) in times {
                assert!((x - (LEFT + (W - LEFT - RIGHT) * t / 10.0)).abs() < 0.051);
            }
        }
    }

    #[test]
    fn differenced_jerks_are_said_on_their_plots() {
        let mut input = long_input();
        assert!(!render(&input).contains("Δa/Δt"));
        input.jerk_source = JerkSource::Differenced;
        let html = render(&input);
        assert!(svg(&html, 0, "jerk").contains("jerk [rad/s³] (Δa/Δt)</tspan>"));
        assert!(!svg(&html, 0, "acceleration").contains("Δa/Δt"));
    }

    #[test]
    fn a_few_events_are_lines_named_on_hover_many_are_one_path() {
        let mut input = long_input();
        let at = |k: usize| super::super::ReportEvent {
            time: 0.01 * k as f64,
            label: format!("pick disc {k} at bar 1"),
        };
        input.events = (0..3).map(at).collect();
        let few = event_marks(&input, &|t| 10.0 * t);
        assert_eq!(few.matches("<line ").count(), 3);
        assert!(few.contains("<title>pick disc 2 at bar 1</title>"));
        input.events = (0..=MAX_NAMED_EVENTS).map(at).collect();
        let many = event_marks(&input, &|t| 10.0 * t);
        assert!(!many.contains("<line "));
        assert_eq!(many.matches('M').count(), MAX_NAMED_EVENTS + 1);
        assert!(many.contains("M10.0 18V128.0"), "{many}");
        assert!(many.contains("<title>101 gripper events"));
    }
}
