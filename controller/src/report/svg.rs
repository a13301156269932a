//! Dependency-free SVG charts: stacked time-series panels and an x-y trajectory panel, with
//! "nice" axis ticks, grid lines, units in the labels and a legend per panel.

use std::fmt::Write as _;

/// One line of a chart.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Dashed line (bounds, references).
    pub dashed: bool,
    /// Draw the points as markers instead of a line (measured data).
    pub markers: bool,
    /// A colour of its own (`#rrggbb`) instead of the next of the palette.
    pub color: Option<&'static str>,
}

impl Series {
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self { label: label.into(), x, y, dashed: false, markers: false, color: None }
    }
    pub fn color(mut self, c: &'static str) -> Self {
        self.color = Some(c);
        self
    }
    pub fn markers(mut self) -> Self {
        self.markers = true;
        self
    }
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// A panel: lines sharing axes.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Same scale on both axes (trajectories).
    pub equal_aspect: bool,
    /// Filled polygons drawn under the lines (obstacles), each a list of (x, y).
    pub polygons: Vec<Vec<(f64, f64)>>,
    /// The axis bounds (x0, x1, y0, y1) to show instead of every point's (what lies
    /// outside is clipped); widened to equal scale when `equal_aspect`.
    pub view: Option<(f64, f64, f64, f64)>,
}

/// The figures' font families, in order of preference (the PNG writer loads these).
pub const FONT_FAMILIES: [&str; 2] = ["DejaVu Sans", "Arial"];

/// The opening tag of a `w` x `h` figure document with its background.
pub fn open_document(w: f64, h: f64) -> String {
    format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="{}, sans-serif"><rect width="100%" height="100%" fill="#fafafa"/>"##,
        FONT_FAMILIES.join(", ")
    )
}

const COLORS: [&str; 10] =
    ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"];

/// Tick positions covering [lo, hi] with about `n` steps of 1, 2 or 5 times a power of ten.
pub fn nice_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(hi > lo) || !lo.is_finite() || !hi.is_finite() {
        return vec![lo];
    }
    let raw = (hi - lo) / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
    let start = (lo / step).ceil() as i64;
    let end = (hi / step).floor() as i64;
    (start..=end).map(|k| k as f64 * step).collect()
}

fn fmt_tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

fn bounds(panel: &Panel) -> Option<(f64, f64, f64, f64)> {
    let mut b = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    let mut add = |x: f64, y: f64| {
        if x.is_finite() && y.is_finite() {
            b.0 = b.0.min(x);
            b.1 = b.1.max(x);
            b.2 = b.2.min(y);
            b.3 = b.3.max(y);
        }
    };
    for s in &panel.series {
        for (x, y) in s.x.iter().zip(&s.y) {
            add(*x, *y);
        }
    }
    for p in &panel.polygons {
        for (x, y) in p {
            add(*x, *y);
        }
    }
    if !b.0.is_finite() {
        return None;
    }
    let pad = |lo: f64, hi: f64| {
        if hi - lo < 1e-12 {
            (lo - 0.5 * lo.abs().max(1.0), hi + 0.5 * hi.abs().max(1.0))
        } else {
            (lo - 0.04 * (hi - lo), hi + 0.04 * (hi - lo))
        }
    };
    let (x0, x1) = pad(b.0, b.1);
    let (y0, y1) = pad(b.2, b.3);
    Some((x0, x1, y0, y1))
}

fn draw_panel(out: &mut String, panel: &Panel, ox: f64, oy: f64, w: f64, h: f64, id: &str) {
    let (ml, mr, mt, mb) = (70.0, 20.0, 28.0, 42.0);
    let (pw, ph) = (w - ml - mr, h - mt - mb);
    let Some((mut x0, mut x1, mut y0, mut y1)) = panel.view.or_else(|| bounds(panel)) else {
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" font-size="13">{}: no data</text>"#,
            ox + ml,
            oy + mt + 20.0,
            esc(&panel.title)
        );
        return;
    };
    if panel.equal_aspect {
        let sx = (x1 - x0) / pw;
        let sy = (y1 - y0) / ph;
        let s = sx.max(sy);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        x0 = cx - 0.5 * s * pw;
        x1 = cx + 0.5 * s * pw;
        y0 = cy - 0.5 * s * ph;
        y1 = cy + 0.5 * s * ph;
    }
    let px = |x: f64| ox + ml + (x - x0) / (x1 - x0) * pw;
    let py = |y: f64| oy + mt + (1.0 - (y - y0) / (y1 - y0)) * ph;
    let _ = writeln!(
        out,
        r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="#fff" stroke="#444"/>"##,
        ox + ml,
        oy + mt,
        pw,
        ph
    );
    for t in nice_ticks(x0, x1, 8) {
        let sx = px(t);
        let _ = writeln!(
            out,
            r##"<line x1="{sx:.1}" y1="{:.1}" x2="{sx:.1}" y2="{:.1}" stroke="#e4e4e4"/><text x="{sx:.1}" y="{:.1}" font-size="11" text-anchor="middle">{}</text>"##,
            oy + mt,
            oy + mt + ph,
            oy + mt + ph + 14.0,
            fmt_tick(t)
        );
    }
    for t in nice_ticks(y0, y1, 5) {
        let sy = py(t);
        let _ = writeln!(
            out,
            r##"<line x1="{:.1}" y1="{sy:.1}" x2="{:.1}" y2="{sy:.1}" stroke="#e4e4e4"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end">{}</text>"##,
            ox + ml,
            ox + ml + pw,
            ox + ml - 5.0,
            sy + 4.0,
            fmt_tick(t)
        );
    }
    let _ = writeln!(
        out,
        r#"<text x="{:.1}" y="{:.1}" font-size="13" font-weight="bold">{}</text>"#,
        ox + ml,
        oy + mt - 8.0,
        esc(&panel.title)
    );
    let _ = writeln!(
        out,
        r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">{}</text>"#,
        ox + ml + 0.5 * pw,
        oy + h - 8.0,
        esc(&panel.x_label)
    );
    let _ = writeln!(
        out,
        r#"<text transform="translate({:.1},{:.1}) rotate(-90)" font-size="12" text-anchor="middle">{}</text>"#,
        ox + 16.0,
        oy + mt + 0.5 * ph,
        esc(&panel.y_label)
    );
    // Clip ids unique in the document: the figure's tag and the panel's index (`figure_tagged`).
    let _ = writeln!(
        out,
        r#"<clipPath id="clip{id}"><rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}"/></clipPath><g clip-path="url(#clip{id})">"#,
        ox + ml,
        oy + mt,
        pw,
        ph
    );
    for poly in &panel.polygons {
        let pts: Vec<String> = poly.iter().map(|(x, y)| format!("{:.1},{:.1}", px(*x), py(*y))).collect();
        let _ =
            writeln!(out, r##"<polygon points="{}" fill="#9a9a9a" stroke="#555" stroke-width="0.8"/>"##, pts.join(" "));
    }
    for (k, s) in panel.series.iter().enumerate() {
        let color = s.color.unwrap_or(COLORS[k % COLORS.len()]);
        if s.markers {
            let stride = (s.x.len() / 3000).max(1);
            for i in (0..s.x.len()).step_by(stride) {
                if s.x[i].is_finite() && s.y[i].is_finite() {
                    let _ = writeln!(
                        out,
                        r#"<circle cx="{:.1}" cy="{:.1}" r="1.8" fill="{color}" fill-opacity="0.6"/>"#,
                        px(s.x[i]),
                        py(s.y[i])
                    );
                }
            }
            continue;
        }
        let mut d = String::with_capacity(s.x.len() * 14);
        let mut pen_up = true;
        // Thin long series to at most ~4000 points per line.
        let stride = (s.x.len() / 4000).max(1);
        for i in (0..s.x.len()).step_by(stride) {
            let (x, y) = (s.x[i], s.y[i]);
            if !x.is_finite() || !y.is_finite() {
                pen_up = true;
                continue;
            }
            let _ = write!(d, "{}{:.1},{:.1} ", if pen_up { "M" } else { "L" }, px(x), py(y));
            pen_up = false;
        }
        let dash = if s.dashed { r#" stroke-dasharray="6,4""# } else { "" };
        let _ = writeln!(out, r#"<path d="{d}" fill="none" stroke="{color}" stroke-width="1.5"{dash}/>"#);
    }
    let _ = writeln!(out, "</g>");
    // Legend.
    if panel.series.len() > 1 || panel.series.first().is_some_and(|s| !s.label.is_empty()) {
        // Series without a label (one of many alike) have no legend entry.
        let labelled = panel.series.iter().enumerate().filter(|(_, s)| !s.label.is_empty());
        for (row, (k, s)) in labelled.enumerate() {
            let color = s.color.unwrap_or(COLORS[k % COLORS.len()]);
            let (lx, ly) = (ox + ml + pw - 150.0, oy + mt + 14.0 + 15.0 * row as f64);
            let dash = if s.dashed {
                r#" stroke-dasharray="6,4""#
            } else if s.markers {
                r#" stroke-dasharray="1,3" stroke-linecap="round""#
            } else {
                ""
            };
            let _ = writeln!(
                out,
                r##"<rect x="{:.1}" y="{:.1}" width="146" height="15" fill="#fff" fill-opacity="0.8"/><line x1="{:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{color}" stroke-width="2"{dash}/><text x="{:.1}" y="{:.1}" font-size="11">{}</text>"##,
                lx - 4.0,
                ly - 10.0,
                lx,
                lx + 18.0,
                lx + 24.0,
                ly + 4.0,
                esc(&s.label)
            );
        }
    }
}

/// A figure of panels in a grid of `cols` columns, each panel `w` by `h` pixels.
pub fn figure(title: &str, panels: &[Panel], cols: usize, w: f64, h: f64) -> String {
    figure_tagged(title, panels, cols, w, h, "")
}

/// [`figure`] with its clip-path ids prefixed by `tag`, for figures nested in one document
/// (the ids depend on nothing but the figure, so the same figure is the same bytes).
pub fn figure_tagged(title: &str, panels: &[Panel], cols: usize, w: f64, h: f64, tag: &str) -> String {
    let cols = cols.max(1);
    let rows = panels.len().div_ceil(cols).max(1);
    let (fw, fh) = (w * cols as f64, h * rows as f64 + 30.0);
    let mut out = String::new();
    let _ = writeln!(out, "{}", open_document(fw, fh));
    let _ = writeln!(
        out,
        r#"<text x="{:.1}" y="20" font-size="15" font-weight="bold" text-anchor="middle">{}</text>"#,
        fw / 2.0,
        esc(title)
    );
    for (i, p) in panels.iter().enumerate() {
        let (r, c) = (i / cols, i % cols);
        draw_panel(&mut out, p, c as f64 * w, 30.0 + r as f64 * h, w, h, &format!("{tag}{i}"));
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(nice_ticks(0.0, 10.0, 5), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        let t = nice_ticks(-0.013, 0.021, 5);
        assert!(t.first().unwrap() >= &-0.013 && t.last().unwrap() <= &0.021 && t.len() >= 3);
    }

    #[test]
    fn figure_is_well_formed_and_survives_empty_and_nan_data() {
        let p = Panel {
            title: "speed".into(),
            x_label: "time [s]".into(),
            y_label: "U [m/s]".into(),
            series: vec![
                Series::new("U", vec![0.0, 1.0, 2.0], vec![1.0, f64::NAN, 3.0]),
                Series::new("bound", vec![0.0, 2.0], vec![4.0, 4.0]).dashed(),
            ],
            ..Default::default()
        };
        let empty = Panel { title: "nothing".into(), ..Default::default() };
        let svg = figure("t <&> test", &[p, empty], 1, 600.0, 250.0);
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("t &lt;&amp;&gt; test") && svg.contains("no data") && svg.contains("stroke-dasharray"));
        assert_eq!(svg.matches("<path").count(), 2);
    }
}
