//! What both sweep maps draw around their squares: the frame of the map, axis ticks in metres,
//! the cell as given (the table's outline, the bars, the swept bar's or row's own place, the
//! robot base), a colour scale, and text lines wrapped so that every text element lies inside
//! the SVG's viewBox.
//!
//! The map is the base frame seen from above: x to the right, y up. Grid point (i, j) is the
//! centre of its square. Widths of text are estimated at [`CHAR_WIDTH`] of the font size per
//! character (above the mean of a sans-serif font), so that what fits by the estimate fits
//! on the page.

use std::fmt::Write as _;

use super::sweep::SweepResult;

/// Estimated width of one character, as a fraction of the font size.
pub const CHAR_WIDTH: f64 = 0.62;
/// The narrowest map drawn, so that its titles and legends have room \[px\].
const MIN_WIDTH: f64 = 560.0;
/// Font size of the body text \[px\].
pub const FONT: f64 = 11.0;
/// Font size of the title \[px\].
pub const TITLE_FONT: f64 = 13.0;
/// Room at the map's left for the y ticks and axis name \[px\].
const LEFT: f64 = 64.0;
/// Room at the map's right for the colour scale \[px\].
const RIGHT: f64 = 130.0;

/// A colour of the viridis scale at `t` ∈ [0, 1] (dark purple … yellow), as `rgb(r,g,b)`:
/// perceptually uniform and readable with the common colour-vision deficiencies.
pub fn viridis(t: f64) -> String {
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

/// Unworkable layouts (light grey), invalid layouts (mid grey), workable ones without a figure
/// (black): no hue, so that they read apart from the viridis scale in any colour vision.
pub const UNWORKABLE: &str = "rgb(225,225,225)";
/// See [`UNWORKABLE`].
pub const INVALID: &str = "rgb(150,150,150)";
/// See [`UNWORKABLE`].
pub const NO_FIGURE: &str = "rgb(0,0,0)";

/// Escapes text for XML.
pub fn xml_text(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Splits `text` at spaces into lines of at most `max_chars` characters (a longer word stays
/// whole on its own line).
pub fn wrap(text: &str, max_chars: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let len = line.chars().count() + usize::from(!line.is_empty()) + word.chars().count();
        if !line.is_empty() && len > max_chars {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// The geometry of one map: where the squares go, and the size of the whole SVG.
pub struct MapFrame {
    /// Side of a square \[px\].
    pub cell: f64,
    /// Left edge of the squares \[px\].
    pub left: f64,
    /// Top edge of the squares \[px\].
    pub top: f64,
    /// Width of the SVG \[px\].
    pub width: f64,
    nx: u64,
    ny: u64,
    x0: f64,
    y0: f64,
    dx: f64,
    dy: f64,
    title: Vec<(String, f64)>,
}

impl MapFrame {
    /// The frame of `result`'s map, with the `title` lines (title font first, then body font)
    /// wrapped to its width.
    pub fn new(result: &SweepResult, title: &[&str]) -> MapFrame {
        let cell = (640.0 / result.nx.max(result.ny) as f64).clamp(2.0, 40.0);
        let width = (LEFT + cell * result.nx as f64 + RIGHT).max(MIN_WIDTH);
        let mut lines = Vec::new();
        for (k, t) in title.iter().enumerate() {
            let font = if k == 0 { TITLE_FONT } else { FONT };
            let max = ((width - 20.0) / (font * CHAR_WIDTH)) as usize;
            lines.extend(wrap(t, max).into_iter().map(|l| (l, font)));
        }
        let top = 14.0 + 16.0 * lines.len() as f64 + 14.0;
        MapFrame {
            cell,
            left: LEFT,
            top,
            width,
            nx: result.nx,
            ny: result.ny,
            x0: result.spec.x.min,
            y0: result.spec.y.min,
            dx: result.spec.x.step,
            dy: result.spec.y.step,
            title: lines,
        }
    }

    /// Width of the squares \[px\].
    pub fn map_width(&self) -> f64 {
        self.cell * self.nx as f64
    }

    /// Height of the squares \[px\].
    pub fn map_height(&self) -> f64 {
        self.cell * self.ny as f64
    }

    /// The pixel column of x \[m\].
    pub fn px(&self, x: f64) -> f64 {
        self.left + self.cell * ((x - self.x0) / self.dx + 0.5)
    }

    /// The pixel row of y \[m\].
    pub fn py(&self, y: f64) -> f64 {
        self.top + self.cell * (self.ny as f64 - 0.5 - (y - self.y0) / self.dy)
    }

    /// The top left corner of square `k` (row by row, y outer).
    pub fn square(&self, k: usize) -> (f64, f64) {
        let (i, j) = (k as u64 % self.nx, k as u64 / self.nx);
        (
            self.left + self.cell * i as f64,
            self.top + self.cell * (self.ny - 1 - j) as f64,
        )
    }

    /// The start of the SVG of height `height` (known once the legend is written): the
    /// element, a white background, the title lines, the clip path of the squares.
    pub fn open(&self, height: f64) -> String {
        let mut out = String::new();
        let (w, h) = (self.width, height);
        let _ = writeln!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"sans-serif\" font-size=\"{FONT}\">"
        );
        let _ = writeln!(
            out,
            "<rect class=\"background\" x=\"0\" y=\"0\" width=\"{w:.0}\" height=\"{h:.0}\" fill=\"white\"/>"
        );
        for (k, (line, font)) in self.title.iter().enumerate() {
            let _ = writeln!(
                out,
                "<text class=\"title\" x=\"10\" y=\"{:.0}\" font-size=\"{font}\">{}</text>",
                18.0 + 16.0 * k as f64,
                xml_text(line)
            );
        }
        let _ = writeln!(
            out,
            "<clipPath id=\"map-area\"><rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\"/></clipPath>",
            self.left,
            self.top,
            self.map_width(),
            self.map_height()
        );
        out
    }

    /// Axis ticks in metres at round values under and left of the squares, the axis names, a
    /// frame round the squares; returns the row below the x axis's name \[px\].
    pub fn axes(&self, out: &mut String) -> f64 {
        let (mw, mh) = (self.map_width(), self.map_height());
        let bottom = self.top + mh;
        let _ = writeln!(
            out,
            "<rect class=\"map-frame\" x=\"{:.1}\" y=\"{:.1}\" width=\"{mw:.1}\" height=\"{mh:.1}\" fill=\"none\" stroke=\"rgb(90,90,90)\" stroke-width=\"0.8\"/>",
            self.left, self.top
        );
        let span = |v0: f64, d: f64, n: u64| (v0 - 0.5 * d, v0 + (n as f64 - 0.5) * d);
        let (xa, xb) = span(self.x0, self.dx, self.nx);
        for (v, label) in ticks(xa, xb, mw) {
            let x = self.px(v);
            let _ = writeln!(
                out,
                "<line class=\"tick\" x1=\"{x:.1}\" x2=\"{x:.1}\" y1=\"{bottom:.1}\" y2=\"{:.1}\" stroke=\"black\" stroke-width=\"0.8\"/><text class=\"tick-label\" data-axis=\"x\" data-value=\"{v}\" x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{label}</text>",
                bottom + 4.0,
                bottom + 15.0
            );
        }
        let (ya, yb) = span(self.y0, self.dy, self.ny);
        for (v, label) in ticks(ya, yb, mh) {
            let y = self.py(v);
            let _ = writeln!(
                out,
                "<line class=\"tick\" x1=\"{:.1}\" x2=\"{:.1}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"black\" stroke-width=\"0.8\"/><text class=\"tick-label\" data-axis=\"y\" data-value=\"{v}\" x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{label}</text>",
                self.left - 4.0,
                self.left,
                self.left - 6.0,
                y + 4.0
            );
        }
        let _ = writeln!(
            out,
            "<text class=\"axis-name\" x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">x [m], robot base frame</text>",
            self.left + mw / 2.0,
            bottom + 30.0
        );
        let _ = writeln!(
            out,
            "<text class=\"axis-name\" x=\"{:.1}\" y=\"{:.1}\">y [m]</text>",
            self.left - 40.0,
            self.top - 6.0
        );
        bottom + 36.0
    }

    /// The cell as given, over the squares (clipped to them): the table's outline, every bar,
    /// the place the sweep moves from (the swept bar's foot, or the row's centre) ringed and
    /// named, and the robot base (the A1 axis at x 0, y 0); what lies off the map is said in
    /// the legend instead (returned as lines).
    pub fn cell_outline(&self, out: &mut String, result: &SweepResult) -> Vec<String> {
        let cell = &result.cell;
        let mut notes = Vec::new();
        out.push_str("<g class=\"cell-as-given\" clip-path=\"url(#map-area)\">\n");
        let t = &cell.table;
        let (x1, x2) = (
            self.px(t.center[0] - t.size[0] / 2.0),
            self.px(t.center[0] + t.size[0] / 2.0),
        );
        let (y1, y2) = (
            self.py(t.center[1] + t.size[1] / 2.0),
            self.py(t.center[1] - t.size[1] / 2.0),
        );
        let scale = self.cell / self.dx;
        let _ = writeln!(
            out,
            "<rect class=\"table-outline\" x=\"{x1:.1}\" y=\"{y1:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"black\" stroke-width=\"1.2\" stroke-dasharray=\"6 3\"><title>the table as given</title></rect>",
            x2 - x1,
            y2 - y1
        );
        if cell.is_stacking() {
            // a stacking cell's places as given, each a circle of its footprint
            for (k, p) in cell.places.iter().enumerate() {
                let (x, y) = (self.px(p.position[0]), self.py(p.position[1]));
                let [sx, sy] = p.footprint();
                let r = (0.5 * sx.max(sy) * scale).max(2.0);
                let _ = writeln!(
                    out,
                    "<circle class=\"place-as-given\" data-place=\"{}\" cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{r:.1}\" fill=\"white\" stroke=\"black\" stroke-width=\"1\"><title>place {} as given</title></circle>",
                    k + 1,
                    xml_text(&p.name)
                );
            }
        } else {
            for (k, b) in cell.bars.iter().enumerate() {
                let (x, y) = (self.px(b.position[0]), self.py(b.position[1]));
                let r = (b.radius * scale).max(2.0);
                let _ = writeln!(
                    out,
                    "<circle class=\"bar-as-given\" data-bar=\"{}\" cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{r:.1}\" fill=\"white\" stroke=\"black\" stroke-width=\"1\"><title>bar {} as given</title></circle>",
                    k + 1,
                    k + 1
                );
            }
        }
        let positions: Vec<[f64; 3]> = if cell.is_stacking() {
            cell.places.iter().map(|p| p.position).collect()
        } else {
            cell.bars.iter().map(|b| b.position).collect()
        };
        let (gx, gy) = match result.spec.bar {
            Some(b) => {
                let p = positions[usize::from(b) - 1];
                (p[0], p[1])
            }
            None => {
                let n = positions.len().max(1) as f64;
                (
                    positions.iter().map(|p| p[0]).sum::<f64>() / n,
                    positions.iter().map(|p| p[1]).sum::<f64>() / n,
                )
            }
        };
        let (x, y) = (self.px(gx), self.py(gy));
        let _ = writeln!(
            out,
            "<circle class=\"as-given\" data-x=\"{gx}\" data-y=\"{gy}\" cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{:.1}\" fill=\"none\" stroke=\"rgb(213,94,0)\" stroke-width=\"2.5\"><title>the layout as given: x {gx:.3} m, y {gy:.3} m</title></circle>",
            (0.5 * self.cell).max(6.0)
        );
        let (bx, by) = (self.px(0.0), self.py(0.0));
        let base_r = (0.1 * scale).max(5.0);
        let _ = writeln!(
            out,
            "<g class=\"robot-base\"><circle cx=\"{bx:.1}\" cy=\"{by:.1}\" r=\"{base_r:.1}\" fill=\"none\" stroke=\"black\" stroke-width=\"1.5\"/><line x1=\"{:.1}\" x2=\"{:.1}\" y1=\"{by:.1}\" y2=\"{by:.1}\" stroke=\"black\"/><line x1=\"{bx:.1}\" x2=\"{bx:.1}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"black\"/><title>the robot base: A1 axis at x 0, y 0</title></g>",
            bx - base_r,
            bx + base_r,
            by - base_r,
            by + base_r
        );
        out.push_str("</g>\n");
        let inside = |x: f64, y: f64| {
            (self.left..=self.left + self.map_width()).contains(&x)
                && (self.top..=self.top + self.map_height()).contains(&y)
        };
        if !inside(bx, by) {
            notes.push("the robot base (x 0, y 0) lies off the map".to_owned());
        }
        if !inside(x, y) {
            notes.push(format!(
                "the layout as given (x {gx:.3} m, y {gy:.3} m) lies off the map"
            ));
        }
        notes
    }

    /// A vertical colour scale at the right of the squares, top = `t` 1 on [`viridis`], with
    /// `name` above it and the labels given at their fractions (0 = bottom).
    pub fn scale(&self, out: &mut String, name: &str, labels: &[(f64, String)]) -> f64 {
        let bx = self.left + self.map_width() + 18.0;
        let bh = self.map_height().max(140.0);
        let _ = writeln!(
            out,
            "<text class=\"scale-name\" x=\"{bx:.0}\" y=\"{:.0}\">{}</text>",
            self.top - 6.0,
            xml_text(name)
        );
        for s in 0..50 {
            let f = f64::from(s) / 49.0;
            let _ = writeln!(
                out,
                "<rect class=\"scale\" x=\"{bx:.0}\" y=\"{:.1}\" width=\"14\" height=\"{:.2}\" fill=\"{}\"/>",
                self.top + bh * f64::from(s) / 50.0,
                bh / 50.0 + 0.3,
                viridis(1.0 - f)
            );
        }
        for (f, label) in labels {
            let y = self.top + bh * (1.0 - f);
            let _ = writeln!(
                out,
                "<line x1=\"{:.0}\" x2=\"{:.0}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"black\"/><text class=\"scale-label\" x=\"{:.0}\" y=\"{:.1}\">{}</text>",
                bx + 14.0,
                bx + 18.0,
                bx + 20.0,
                y + 4.0,
                xml_text(label)
            );
        }
        self.top + bh
    }

    /// Swatches with their meaning and the legend lines, wrapped, from row `y` on; closes the
    /// SVG element and returns the SVG's height.
    pub fn legend(
        &self,
        out: &mut String,
        y: f64,
        swatches: &[(&str, &str)],
        lines: &[String],
    ) -> f64 {
        let mut y = y + 6.0;
        let mut x = 10.0;
        for (fill, label) in swatches {
            let w = 22.0 + label.chars().count() as f64 * FONT * CHAR_WIDTH;
            if x + w > self.width - 10.0 {
                x = 10.0;
                y += 16.0;
            }
            let _ = writeln!(
                out,
                "<rect class=\"swatch\" x=\"{x:.0}\" y=\"{:.0}\" width=\"12\" height=\"12\" fill=\"{fill}\" stroke=\"rgb(90,90,90)\" stroke-width=\"0.5\"/><text class=\"legend\" x=\"{:.0}\" y=\"{:.0}\">{}</text>",
                y,
                x + 16.0,
                y + 10.0,
                xml_text(label)
            );
            x += w + 12.0;
        }
        y += 16.0;
        let max = ((self.width - 20.0) / (FONT * CHAR_WIDTH)) as usize;
        for line in lines {
            for l in wrap(line, max) {
                y += 15.0;
                let _ = writeln!(
                    out,
                    "<text class=\"legend\" x=\"10\" y=\"{y:.0}\">{}</text>",
                    xml_text(&l)
                );
            }
        }
        out.push_str("</svg>\n");
        y + 10.0
    }
}

/// Round tick values between `a` and `b` (a 1, 2 or 5 step, at least ~45 px apart over
/// `length` px), with their labels in metres to the step's decimals.
fn ticks(a: f64, b: f64, length: f64) -> Vec<(f64, String)> {
    let span = (b - a).max(1e-9);
    let most = (length / 45.0).floor().max(1.0);
    let raw = span / most;
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * p);
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let first = (a / step).ceil() as i64;
    let last = (b / step).floor() as i64;
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            let v = if v.abs() < 1e-12 { 0.0 } else { v };
            (v, format!("{v:.decimals$}"))
        })
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_within_the_span() {
        let t = ticks(-0.45, 0.45, 300.0);
        let v: Vec<f64> = t.iter().map(|p| p.0).collect();
        assert_eq!(v, [-0.4, -0.2, 0.0, 0.2, 0.4]);
        assert_eq!(t[2].1, "0.0");
        let t = ticks(0.275, 0.925, 336.0);
        assert_eq!(t.first().unwrap().1, "0.3");
        assert!(t.iter().all(|p| (0.275..=0.925).contains(&p.0)));
        assert_eq!(ticks(0.49, 0.51, 24.0)[0].1, "0.50");
    }

    #[test]
    fn wrapping_keeps_every_word_within_the_width() {
        let text = "light grey: unworkable · mid grey: invalid layout · black: workable, not timed";
        let lines = wrap(text, 30);
        assert!(lines.iter().all(|l| l.chars().count() <= 30), "{lines:?}");
        assert_eq!(lines.join(" "), text);
        assert_eq!(wrap("a verylongword b", 4), ["a", "verylongword", "b"]);
    }

    /// Every `<text>` of `svg`, by its estimated extent, lies inside the viewBox, and the SVG
    /// parses as XML. Returns the texts' contents.
    pub(crate) fn texts_inside_the_view_box(svg: &str) -> Vec<String> {
        use quick_xml::events::Event;
        let mut reader = quick_xml::Reader::from_str(svg);
        let (mut w, mut h) = (f64::NAN, f64::NAN);
        let mut texts = Vec::new();
        let mut open: Option<(f64, f64, f64, String)> = None;
        let mut content = String::new();
        loop {
            match reader.read_event().expect("the SVG is XML") {
                Event::Start(e) | Event::Empty(e) => {
                    let attr = |name: &str| {
                        e.attributes()
                            .flatten()
                            .find(|a| a.key.as_ref() == name.as_bytes())
                            .map(|a| String::from_utf8_lossy(&a.value).into_owned())
                    };
                    let num = |name: &str| attr(name).and_then(|v| v.parse::<f64>().ok());
                    match e.name().as_ref() {
                        b"svg" => {
                            let vb: Vec<f64> = attr("viewBox")
                                .unwrap()
                                .split(' ')
                                .map(|v| v.parse().unwrap())
                                .collect();
                            (w, h) = (vb[2], vb[3]);
                            assert_eq!(num("width"), Some(w));
                            assert_eq!(num("height"), Some(h));
                        }
                        b"text" => {
                            let font = num("font-size").unwrap_or(FONT);
                            open = Some((
                                num("x").unwrap(),
                                num("y").unwrap(),
                                font,
                                attr("text-anchor").unwrap_or_else(|| "start".into()),
                            ));
                            content.clear();
                        }
                        _ => {}
                    }
                }
                Event::Text(t) if open.is_some() => {
                    content.push_str(&t.decode().unwrap());
                }
                Event::GeneralRef(r) if open.is_some() => {
                    let name: &[u8] = &r;
                    content.push_str(match name {
                        b"amp" => "&",
                        b"lt" => "<",
                        _ => ">",
                    });
                }
                Event::End(e) if e.name().as_ref() == b"text" => {
                    let (x, y, font, anchor) = open.take().unwrap();
                    let width = content.chars().count() as f64 * font * CHAR_WIDTH;
                    let (x0, x1) = match anchor.as_str() {
                        "end" => (x - width, x),
                        "middle" => (x - width / 2.0, x + width / 2.0),
                        _ => (x, x + width),
                    };
                    assert!(
                        x0 >= 0.0 && x1 <= w && y - font >= 0.0 && y + 0.3 * font <= h,
                        "`{content}` at x {x0:.0} … {x1:.0}, y {y:.0} is outside the viewBox {w} × {h}"
                    );
                    texts.push(content.clone());
                }
                Event::Eof => break,
                _ => {}
            }
        }
        texts
    }
}
