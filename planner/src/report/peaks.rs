//! The table of limit usage: for each joint, the range of its positions and the least margin
//! to its position limits, and the peak |velocity|, |acceleration| and |jerk| with the time of
//! the peak (its first) and the share of the limit it uses.
//!
//! Values are shown in degrees, and in rad on the page's toggle (as the plots are): each value
//! is written twice, in a `deg` and a `rad` span, and the page shows one of them.
//!
//! Each cell carries its figures as data attributes (`data-joint`, `data-quantity`, and
//! `data-min` / `data-max` for positions, `data-peak` / `data-limit` / `data-time` for the
//! others), in rad, rounded to 1e-6, for readers of the page.

use std::fmt::Write as _;

use super::plots::Quantity;
use super::{esc, r6, ReportInput};

/// A value for the table: four significant figures or so.
fn num(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.3}")
    }
}

/// A value given in rad (per s, s², s³) as the page shows it: in degrees, or in rad on the
/// toggle.
fn both(v: f64) -> String {
    format!(
        "<span class=\"deg\">{}</span><span class=\"rad\">{}</span>",
        num(v.to_degrees()),
        num(v)
    )
}

/// The lowest and highest finite value of `q` at `joint`, and the largest |value| with the
/// first sample where it is reached.
fn extremes(input: &ReportInput, joint: usize, q: Quantity) -> Option<(f64, f64, usize, f64)> {
    let mut out: Option<(f64, f64, usize, f64)> = None;
    for (i, s) in input.samples.iter().enumerate() {
        let v = q.value(s, joint);
        if !v.is_finite() {
            continue;
        }
        let (low, high, at, peak) = out.get_or_insert((v, v, i, v.abs()));
        *low = low.min(v);
        *high = high.max(v);
        if v.abs() > *peak {
            (*at, *peak) = (i, v.abs());
        }
    }
    out
}

/// One cell of the table.
fn cell(input: &ReportInput, joint: usize, q: Quantity) -> String {
    let [lower, upper] = q.limits(&input.limits, joint);
    let Some((min, max, at, peak)) = extremes(input, joint, q) else {
        return format!(
            "<td data-joint=\"{joint}\" data-quantity=\"{}\">—</td>",
            q.name()
        );
    };
    let mut out = String::new();
    if q == Quantity::Position {
        let range = upper - lower;
        let margin = (min - lower).min(upper - max);
        let _ = write!(
            out,
            "<td data-joint=\"{joint}\" data-quantity=\"position\" data-min=\"{}\" data-max=\"{}\">{} … {}",
            r6(min),
            r6(max),
            both(min),
            both(max)
        );
        if range > 0.0 && range.is_finite() {
            let _ = write!(
                out,
                " <span class=\"usage\">(margin {:.1} % of the range)</span>",
                100.0 * margin / range
            );
        }
        out.push_str("</td>");
        return out;
    }
    let time = input.samples[at].time;
    let _ = write!(
        out,
        "<td data-joint=\"{joint}\" data-quantity=\"{}\" data-peak=\"{}\" data-limit=\"{}\" data-time=\"{}\">{} <span class=\"usage\">",
        q.name(),
        r6(peak),
        r6(upper),
        r6(time),
        both(peak)
    );
    if upper > 0.0 && upper.is_finite() {
        let _ = write!(out, "({:.1} % of {}", 100.0 * peak / upper, both(upper));
    } else {
        let _ = write!(out, "(limit {}", both(upper));
    }
    let _ = write!(out, ", at {time:.3} s)</span></td>");
    out
}

/// The table, one row per joint.
pub(super) fn render(input: &ReportInput) -> String {
    let mut out = String::from("<table class=\"peaks\">\n<tr><th>joint</th>");
    for q in Quantity::ALL {
        let title = if q == Quantity::Position {
            "position"
        } else {
            &format!("peak |{}|", q.name())
        };
        let _ = write!(
            out,
            "<th>{title} [<span class=\"deg\">{}</span><span class=\"rad\">{}</span>]{}</th>",
            q.unit_deg(),
            q.unit(),
            q.note(input.jerk_source)
        );
    }
    out.push_str("</tr>\n");
    if input.samples.is_empty() {
        out.push_str("</table>\n");
        return out;
    }
    for j in 0..6 {
        let _ = write!(out, "<tr><th>{}</th>", esc(&input.joint_name(j)));
        for q in Quantity::ALL {
            out.push_str(&cell(input, j, q));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::plots::tests::{attr, long_input, SPIKE};

    /// The cell of joint `joint`, quantity `q`.
    fn td<'a>(html: &'a str, joint: usize, q: &str) -> &'a str {
        let key = format!("<td data-joint=\"{joint}\" data-quantity=\"{q}\"");
        let at = html
            .find(&key)
            .unwrap_or_else(|| panic!("no {q} of joint {joint}"));
        &html[at..at + html[at..].find("</td>").unwrap()]
    }

    #[test]
    fn the_table_gives_each_joints_peak_jerk_its_time_and_its_share_of_the_limit() {
        let input = long_input();
        let html = render(&input);
        let l = &input.limits;
        for j in 0..6 {
            let (i, peak) = input
                .samples
                .iter()
                .enumerate()
                .map(|(i, s)| (i, s.jerks[j].abs()))
                .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a });
            let cell = td(&html, j, "jerk");
            assert!((attr(cell, "data-peak") - peak).abs() < 1e-6, "joint {j}");
            assert!((attr(cell, "data-limit") - l.max_jerk[j]).abs() < 1e-6);
            assert!((attr(cell, "data-time") - input.samples[i].time).abs() < 1e-6);
            let share = format!(
                "({:.1} % of <span class=\"deg\">{}</span><span class=\"rad\">{}</span>",
                100.0 * peak / l.max_jerk[j],
                num(l.max_jerk[j].to_degrees()),
                num(l.max_jerk[j])
            );
            assert!(cell.contains(&share), "{cell}");
        }
        let spike = td(&html, 1, "jerk");
        assert!((attr(spike, "data-time") - input.samples[SPIKE].time).abs() < 1e-9);
        assert!(spike.contains("(150.0 % of"), "{spike}");
        // The other columns are read from their own quantity.
        let v = td(&html, 3, "velocity");
        assert!((attr(v, "data-peak") - 0.5 * l.max_velocity[3]).abs() < 1e-5);
        assert!((attr(v, "data-limit") - l.max_velocity[3]).abs() < 1e-6);
        let a = td(&html, 3, "acceleration");
        assert!((attr(a, "data-peak") - 0.6 * l.max_acceleration[3]).abs() < 1e-5);
        let p = td(&html, 0, "position");
        assert!(
            (attr(p, "data-max") - 0.2).abs() < 1e-6 && (attr(p, "data-min") + 0.2).abs() < 1e-6
        );
        assert!(html.contains(
            "<th>peak |jerk| [<span class=\"deg\">°/s³</span><span class=\"rad\">rad/s³</span>]</th>"
        ));
        // degrees shown by default: 0.2 rad is 11.459°
        assert!(
            p.contains("<span class=\"deg\">11.459</span><span class=\"rad\">0.200</span>"),
            "{p}"
        );
    }
}
