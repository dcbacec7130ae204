//! A small SVG plot writer: stacked panels with linear or log₁₀ axes, ticks, grid, labelled
//! series and a legend below each panel (so it never covers data). Text is plain SVG `<text>`
//! (no font files, no system libraries); any SVG viewer lays it out.
//!
//! Every series is one `<g class="series" data-id="…" data-label="…">` and every axis label a
//! `<text class="axis-label" data-axis="x|y">`, so tests can find them by parsing the SVG.

use std::fmt::Write as _;

/// An axis scale.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    Linear,
    /// Base-10 logarithmic; non-positive values are not drawn (lines break there).
    Log10,
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Line,
    /// Open circles.
    Circles,
    /// `×` marks.
    Crosses,
}

/// One data series.
#[derive(Clone, Debug)]
pub struct Series {
    /// Stable identifier (`data-id`), e.g. `envelope:paper`.
    pub id: String,
    /// Legend text; `None`: not in the legend.
    pub label: Option<String>,
    pub points: Vec<(f64, f64)>,
    pub color: String,
    /// SVG `stroke-dasharray`, e.g. `"6,4"`.
    pub dash: Option<String>,
    pub width: f64,
    pub kind: Kind,
}

impl Series {
    pub fn line(id: String, points: Vec<(f64, f64)>) -> Series {
        Series {
            id,
            label: None,
            points,
            color: "#333333".into(),
            dash: None,
            width: 1.2,
            kind: Kind::Line,
        }
    }
    pub fn markers(id: String, points: Vec<(f64, f64)>) -> Series {
        Series {
            kind: Kind::Circles,
            ..Series::line(id, points)
        }
    }
    pub fn label(mut self, label: String) -> Series {
        self.label = Some(label);
        self
    }
    pub fn color(mut self, color: &str) -> Series {
        self.color = color.into();
        self
    }
    pub fn dashed(mut self, dash: &str) -> Series {
        self.dash = Some(dash.into());
        self
    }
    pub fn width(mut self, w: f64) -> Series {
        self.width = w;
        self
    }
    pub fn cross(mut self) -> Series {
        self.kind = Kind::Crosses;
        self
    }
}

/// One panel: a title, two axes, series, and notes printed under the legend.
#[derive(Clone, Debug)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_scale: Scale,
    pub y_scale: Scale,
    /// Same units per pixel on both axes (linear axes only).
    pub equal_aspect: bool,
    pub series: Vec<Series>,
    pub notes: Vec<String>,
    /// Height of the plotting area in pixels (an equal-aspect panel chooses its own).
    pub height: f64,
}

impl Panel {
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Panel {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            equal_aspect: false,
            series: Vec::new(),
            notes: Vec::new(),
            height: 300.0,
        }
    }
    pub fn y_scale(mut self, s: Scale) -> Panel {
        self.y_scale = s;
        self
    }
    pub fn x_scale(mut self, s: Scale) -> Panel {
        self.x_scale = s;
        self
    }
    pub fn equal_aspect(mut self) -> Panel {
        self.equal_aspect = true;
        self
    }
}

/// A figure: a title and panels stacked top to bottom.
#[derive(Clone, Debug)]
pub struct Figure {
    pub title: String,
    pub panels: Vec<Panel>,
    pub width: f64,
}

/// A colour-blind-friendly palette (Tableau 10), cycled.
pub fn palette(i: usize) -> &'static str {
    const P: [&str; 10] = [
        "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
        "#bcbd22", "#17becf",
    ];
    P[i % P.len()]
}

const LEFT: f64 = 92.0;
const RIGHT: f64 = 28.0;
const FONT: &str = "DejaVu Sans, Verdana, Arial, Helvetica, sans-serif";
const LEGEND_ROW: f64 = 20.0;
/// Approximate advance of a character at 12 px (for laying out the legend).
const CHAR_W: f64 = 7.0;

/// An axis after layout: data range and pixel range.
#[derive(Clone, Copy, Debug)]
struct Axis {
    scale: Scale,
    lo: f64,
    hi: f64,
    p0: f64,
    p1: f64,
}

impl Axis {
    fn value(&self, v: f64) -> Option<f64> {
        match self.scale {
            Scale::Linear => v.is_finite().then_some(v),
            Scale::Log10 => (v > 0.0 && v.is_finite()).then(|| v.log10()),
        }
    }
    /// Pixel coordinate of data value `v`, `None` if it cannot be drawn.
    fn px(&self, v: f64) -> Option<f64> {
        let u = self.value(v)?;
        Some(self.p0 + (u - self.lo) / (self.hi - self.lo) * (self.p1 - self.p0))
    }
}

impl Figure {
    pub fn new(title: String) -> Figure {
        Figure {
            title,
            panels: Vec::new(),
            width: 960.0,
        }
    }

    /// The SVG document.
    pub fn render(&self) -> String {
        let w = self.width;
        let mut body = String::new();
        let mut y = 44.0;
        for (i, p) in self.panels.iter().enumerate() {
            y = render_panel(&mut body, p, i, y, w) + 26.0;
        }
        let h = y.ceil();
        let mut o = String::new();
        let _ = writeln!(
            o,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
             viewBox=\"0 0 {w} {h}\" font-family=\"{FONT}\" font-size=\"12\">"
        );
        let _ = writeln!(o, "<title>{}</title>", esc(&self.title));
        let _ = writeln!(
            o,
            "<rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>"
        );
        let _ = writeln!(
            o,
            "<text class=\"figure-title\" x=\"{}\" y=\"26\" font-size=\"16\" \
             font-weight=\"bold\" text-anchor=\"middle\">{}</text>",
            w / 2.0,
            esc(&self.title)
        );
        o.push_str(&body);
        o.push_str("</svg>\n");
        o
    }
}

/// Data range of a panel's series on one axis (transformed for log scales).
fn data_range(p: &Panel, scale: Scale, pick: impl Fn(&(f64, f64)) -> f64) -> Option<(f64, f64)> {
    let probe = Axis {
        scale,
        lo: 0.0,
        hi: 1.0,
        p0: 0.0,
        p1: 1.0,
    };
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in &p.series {
        for pt in &s.points {
            if let Some(u) = probe.value(pick(pt)) {
                lo = lo.min(u);
                hi = hi.max(u);
            }
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// A "nice" step (1, 2 or 5 × 10^k) near `raw`.
fn nice_step(raw: f64) -> f64 {
    let e = raw.log10().floor();
    let f = raw / 10f64.powf(e);
    let m = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    m * 10f64.powf(e)
}

/// Range of an axis in transformed units: log axes snap to whole decades; linear axes are
/// exact (`pad = 0`) or padded by a fraction of the range.
fn axis_range(range: Option<(f64, f64)>, scale: Scale, pad: f64) -> (f64, f64) {
    let (lo, hi) = range.unwrap_or((0.0, 1.0));
    match scale {
        Scale::Log10 => {
            // At least 0.15 decade of headroom so a curve never runs along the frame.
            let (a, mut b) = ((lo - 0.15).floor(), (hi + 0.15).ceil());
            if b <= a {
                b = a + 1.0;
            }
            (a, b)
        }
        Scale::Linear => {
            if hi > lo {
                let d = (hi - lo) * pad;
                (lo - d, hi + d)
            } else {
                let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
                (lo - d, hi + d)
            }
        }
    }
}

/// Ticks of an axis: (position in transformed units, label, major?).
fn ticks(axis: &Axis) -> Vec<(f64, TickLabel, bool)> {
    let mut out = Vec::new();
    match axis.scale {
        Scale::Linear => {
            let step = nice_step((axis.hi - axis.lo) / 6.0);
            let first = (axis.lo / step).ceil();
            let last = (axis.hi / step).floor();
            let decimals = (-step.log10().floor()).max(0.0) as usize;
            let big = axis.lo.abs().max(axis.hi.abs());
            let mut j = first;
            while j <= last + 1e-9 {
                let v = j * step;
                let label = if big >= 1e5 || step < 1e-4 {
                    TickLabel::Plain(format!("{:.1e}", v + 0.0))
                } else {
                    TickLabel::Plain(minus(&format!("{:.*}", decimals, v + 0.0)))
                };
                out.push((v, label, true));
                j += 1.0;
            }
        }
        Scale::Log10 => {
            let (a, b) = (axis.lo.round() as i64, axis.hi.round() as i64);
            let decades = (b - a).max(1);
            // Label every decade, or every 2nd, 5th, 10th, … (multiples of it) so that at most
            // about eight are labelled.
            let every = if decades <= 8 {
                1
            } else {
                nice_step(decades as f64 / 8.0).round() as i64
            };
            for e in a..=b {
                let major = e.rem_euclid(every) == 0;
                let label = if major {
                    TickLabel::Power(e)
                } else {
                    TickLabel::None
                };
                out.push((e as f64, label, major));
                if decades <= 4 && e < b {
                    for m in 2..=9 {
                        out.push((e as f64 + (m as f64).log10(), TickLabel::None, false));
                    }
                }
            }
        }
    }
    out
}

#[derive(Clone, Debug)]
enum TickLabel {
    None,
    Plain(String),
    /// `10^e`.
    Power(i64),
}

/// Unicode minus for negative numbers.
fn minus(s: &str) -> String {
    s.replacen('-', "−", 1)
}

/// Renders one panel whose top is at `y`; returns the bottom.
fn render_panel(o: &mut String, p: &Panel, idx: usize, y: f64, width: f64) -> f64 {
    let (xa, ya, plot_h) = panel_axes(p, y, width);
    let (x0, x1, top, bottom) = (xa.p0, xa.p1, ya.p1, ya.p0);
    let plot_w = x1 - x0;
    let _ = writeln!(o, "<g class=\"panel\" data-index=\"{idx}\">");
    let _ = writeln!(
        o,
        "<text class=\"panel-title\" x=\"{x0}\" y=\"{:.1}\" font-size=\"14\" \
         font-weight=\"bold\">{}</text>",
        y + 18.0,
        esc(&p.title)
    );
    let _ = writeln!(
        o,
        "<clipPath id=\"clip{idx}\"><rect x=\"{x0}\" y=\"{top:.1}\" width=\"{plot_w}\" \
         height=\"{plot_h:.1}\"/></clipPath>"
    );
    let (grid, labels) = grid_and_ticks(&xa, &ya, plot_h);
    o.push_str(&grid);
    // Series, clipped to the plotting area.
    let _ = writeln!(o, "<g clip-path=\"url(#clip{idx})\">");
    for s in &p.series {
        render_series(o, s, &xa, &ya);
    }
    o.push_str("</g>\n");
    // Frame, tick labels, axis labels.
    let _ = writeln!(
        o,
        "<rect x=\"{x0}\" y=\"{top:.1}\" width=\"{plot_w}\" height=\"{plot_h:.1}\" \
         fill=\"none\" stroke=\"#000000\"/>"
    );
    o.push_str(&labels);
    let _ = writeln!(
        o,
        "<text class=\"axis-label\" data-axis=\"x\" x=\"{:.1}\" y=\"{:.1}\" font-size=\"13\" \
         text-anchor=\"middle\">{}</text>",
        x0 + plot_w / 2.0,
        bottom + 38.0,
        esc(&axis_title(&p.x_label, p.x_scale))
    );
    let (lx, ly) = (22.0, top + plot_h / 2.0);
    let _ = writeln!(
        o,
        "<text class=\"axis-label\" data-axis=\"y\" x=\"{lx}\" y=\"{ly:.1}\" font-size=\"13\" \
         text-anchor=\"middle\" transform=\"rotate(-90 {lx} {ly:.1})\">{}</text>",
        esc(&axis_title(&p.y_label, p.y_scale))
    );
    let end = legend_and_notes(o, p, x0, x1, bottom);
    o.push_str("</g>\n");
    end
}

/// The panel's axes: data ranges padded (equal units on both axes when asked, for linear
/// scales), the plotting area below the title at `y`; and the area's height.
fn panel_axes(p: &Panel, y: f64, width: f64) -> (Axis, Axis, f64) {
    let x0 = LEFT;
    let x1 = width - RIGHT;
    let plot_w = x1 - x0;
    let xr = data_range(p, p.x_scale, |pt| pt.0);
    let yr = data_range(p, p.y_scale, |pt| pt.1);
    let lin = p.x_scale == Scale::Linear && p.y_scale == Scale::Linear;
    let (mut xl, mut xh) = axis_range(xr, p.x_scale, if p.equal_aspect { 0.05 } else { 0.0 });
    let (mut yl, mut yh) = axis_range(yr, p.y_scale, 0.06);
    let mut plot_h = p.height;
    if p.equal_aspect && lin {
        let (rx, ry) = (xh - xl, yh - yl);
        plot_h = (plot_w * ry / rx).clamp(280.0, 480.0);
        let upp = (rx / plot_w).max(ry / plot_h); // units per pixel
        let (cx, cy) = ((xl + xh) / 2.0, (yl + yh) / 2.0);
        xl = cx - upp * plot_w / 2.0;
        xh = cx + upp * plot_w / 2.0;
        yl = cy - upp * plot_h / 2.0;
        yh = cy + upp * plot_h / 2.0;
    }
    let top = y + 30.0;
    let bottom = top + plot_h;
    let xa = Axis {
        scale: p.x_scale,
        lo: xl,
        hi: xh,
        p0: x0,
        p1: x1,
    };
    let ya = Axis {
        scale: p.y_scale,
        lo: yl,
        hi: yh,
        p0: bottom,
        p1: top,
    };
    (xa, ya, plot_h)
}

/// The grid lines and tick marks (one string) and the tick labels (another): labels are
/// drawn over the series, the grid under them. `plot_h` is the area's height as laid out.
fn grid_and_ticks(xa: &Axis, ya: &Axis, plot_h: f64) -> (String, String) {
    let (x0, x1, top, bottom) = (xa.p0, xa.p1, ya.p1, ya.p0);
    let (xl, xh, yl, yh) = (xa.lo, xa.hi, ya.lo, ya.hi);
    let plot_w = x1 - x0;
    // Grid and ticks.
    let tx = |u: f64| x0 + (u - xl) / (xh - xl) * plot_w;
    let ty = |u: f64| bottom - (u - yl) / (yh - yl) * plot_h;
    let mut grid = String::new();
    let mut labels = String::new();
    for (u, label, major) in ticks(xa) {
        let px = tx(u);
        if px < x0 - 0.5 || px > x1 + 0.5 {
            continue;
        }
        let len = if major { 6.0 } else { 3.0 };
        if major {
            let _ = writeln!(
                grid,
                "<line x1=\"{px:.2}\" y1=\"{top:.1}\" x2=\"{px:.2}\" y2=\"{bottom:.1}\" \
                 stroke=\"#e4e4e4\"/>"
            );
        }
        let _ = writeln!(
            grid,
            "<line x1=\"{px:.2}\" y1=\"{bottom:.1}\" x2=\"{px:.2}\" y2=\"{:.1}\" \
             stroke=\"#000000\"/>",
            bottom + len
        );
        tick_text(&mut labels, &label, px, bottom + 19.0, "middle");
    }
    for (u, label, major) in ticks(ya) {
        let py = ty(u);
        if py < top - 0.5 || py > bottom + 0.5 {
            continue;
        }
        let len = if major { 6.0 } else { 3.0 };
        if major {
            let _ = writeln!(
                grid,
                "<line x1=\"{x0}\" y1=\"{py:.2}\" x2=\"{x1}\" y2=\"{py:.2}\" stroke=\"#e4e4e4\"/>"
            );
        }
        let _ = writeln!(
            grid,
            "<line x1=\"{:.1}\" y1=\"{py:.2}\" x2=\"{x0}\" y2=\"{py:.2}\" stroke=\"#000000\"/>",
            x0 - len
        );
        tick_text(&mut labels, &label, x0 - 9.0, py + 4.0, "end");
    }
    (grid, labels)
}

/// The legend (rows below the axis label) and the notes; returns the panel's lower edge.
fn legend_and_notes(o: &mut String, p: &Panel, x0: f64, x1: f64, bottom: f64) -> f64 {
    // Legend (below the axis label) and notes.
    let mut ly = bottom + 62.0;
    let mut lx = x0;
    let mut any = false;
    let _ = writeln!(o, "<g class=\"legend\">");
    for s in p.series.iter() {
        let Some(label) = &s.label else { continue };
        let w = 44.0 + CHAR_W * label.chars().count() as f64 + 24.0;
        if lx > x0 && lx + w > x1 {
            lx = x0;
            ly += LEGEND_ROW;
        }
        any = true;
        let mid = ly - 4.0;
        match s.kind {
            Kind::Line => {
                let _ = writeln!(
                    o,
                    "<line x1=\"{lx:.1}\" y1=\"{mid:.1}\" x2=\"{:.1}\" y2=\"{mid:.1}\" \
                     stroke=\"{}\" stroke-width=\"{}\"{}/>",
                    lx + 34.0,
                    s.color,
                    s.width.max(1.5),
                    dash_attr(s)
                );
            }
            Kind::Circles | Kind::Crosses => marker(o, s, lx + 17.0, mid),
        }
        let _ = writeln!(
            o,
            "<text x=\"{:.1}\" y=\"{ly:.1}\">{}</text>",
            lx + 42.0,
            esc(label)
        );
        lx += w;
    }
    o.push_str("</g>\n");
    if any {
        ly += LEGEND_ROW;
    }
    for note in &p.notes {
        let _ = writeln!(
            o,
            "<text class=\"note\" x=\"{x0}\" y=\"{ly:.1}\" font-style=\"italic\">{}</text>",
            esc(note)
        );
        ly += LEGEND_ROW;
    }
    ly - LEGEND_ROW + 6.0
}

fn axis_title(label: &str, scale: Scale) -> String {
    match scale {
        Scale::Linear => label.to_string(),
        Scale::Log10 => format!("{label}  (log scale)"),
    }
}

fn tick_text(o: &mut String, label: &TickLabel, x: f64, y: f64, anchor: &str) {
    match label {
        TickLabel::None => {}
        TickLabel::Plain(s) => {
            let _ = writeln!(
                o,
                "<text class=\"tick\" x=\"{x:.2}\" y=\"{y:.2}\" text-anchor=\"{anchor}\">{}</text>",
                esc(s)
            );
        }
        TickLabel::Power(e) => {
            // "10" and a raised exponent; the exponent is drawn as its own text so no viewer
            // needs tspan baseline support. With anchor "end" the exponent ends at x.
            let exp = minus(&e.to_string());
            let ew = 6.0 * exp.chars().count() as f64;
            let (bx, ex) = match anchor {
                "end" => (x - ew - 1.0, x - ew),
                _ => (x - ew / 2.0, x - ew / 2.0 + 1.0),
            };
            let _ = writeln!(
                o,
                "<text class=\"tick\" x=\"{bx:.2}\" y=\"{y:.2}\" text-anchor=\"end\">10</text>\
                 <text class=\"tick\" x=\"{ex:.2}\" y=\"{:.2}\" font-size=\"9\">{}</text>",
                y - 6.0,
                esc(&exp)
            );
        }
    }
}

fn dash_attr(s: &Series) -> String {
    s.dash
        .as_ref()
        .map(|d| format!(" stroke-dasharray=\"{d}\""))
        .unwrap_or_default()
}

fn marker(o: &mut String, s: &Series, x: f64, y: f64) {
    match s.kind {
        Kind::Crosses => {
            let r = 5.0;
            let _ = writeln!(
                o,
                "<path d=\"M{:.2},{:.2}L{:.2},{:.2}M{:.2},{:.2}L{:.2},{:.2}\" stroke=\"{}\" \
                 stroke-width=\"2\" fill=\"none\"/>",
                x - r,
                y - r,
                x + r,
                y + r,
                x - r,
                y + r,
                x + r,
                y - r,
                s.color
            );
        }
        _ => {
            let _ = writeln!(
                o,
                "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"4\" fill=\"#ffffff\" stroke=\"{}\" \
                 stroke-width=\"1.8\"/>",
                s.color
            );
        }
    }
}

/// Draws a series: polylines broken where a point cannot be drawn, thinned to points at
/// least a third of a pixel apart (the last point of every run is kept).
fn render_series(o: &mut String, s: &Series, xa: &Axis, ya: &Axis) {
    let label = s.label.as_deref().unwrap_or("");
    let _ = writeln!(
        o,
        "<g class=\"series\" data-id=\"{}\" data-label=\"{}\">",
        esc(&s.id),
        esc(label)
    );
    match s.kind {
        Kind::Line => {
            let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for &(x, y) in &s.points {
                match (xa.px(x), ya.px(y)) {
                    (Some(px), Some(py)) => runs.last_mut().unwrap().push((px, py)),
                    _ => {
                        if !runs.last().unwrap().is_empty() {
                            runs.push(Vec::new());
                        }
                    }
                }
            }
            for run in runs.iter().filter(|r| !r.is_empty()) {
                let mut d = String::new();
                let mut last: Option<(f64, f64)> = None;
                for (k, &(px, py)) in run.iter().enumerate() {
                    let keep = match last {
                        None => true,
                        Some((lx, ly)) => {
                            (px - lx).abs() + (py - ly).abs() >= 0.33 || k + 1 == run.len()
                        }
                    };
                    if keep {
                        let _ = write!(d, "{px:.2},{py:.2} ");
                        last = Some((px, py));
                    }
                }
                if run.len() == 1 {
                    let (px, py) = run[0];
                    let _ = write!(d, "{:.2},{py:.2} ", px + 0.01);
                }
                let _ = writeln!(
                    o,
                    "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" \
                     stroke-linejoin=\"round\"{}/>",
                    d.trim_end(),
                    s.color,
                    s.width,
                    dash_attr(s)
                );
            }
        }
        Kind::Circles | Kind::Crosses => {
            for &(x, y) in &s.points {
                if let (Some(px), Some(py)) = (xa.px(x), ya.px(y)) {
                    marker(o, s, px, py);
                }
            }
        }
    }
    o.push_str("</g>\n");
}

/// Escapes text for SVG content and attributes.
pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            _ => o.push(c),
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(0.3), 0.5);
        assert_eq!(nice_step(1.0), 1.0);
        assert_eq!(nice_step(3.4), 5.0);
        assert_eq!(nice_step(7.0), 10.0);
    }

    #[test]
    fn log_axis_snaps_to_decades() {
        assert_eq!(
            axis_range(Some((-5.3, 0.4)), Scale::Log10, 0.0),
            (-6.0, 1.0)
        );
    }
}
