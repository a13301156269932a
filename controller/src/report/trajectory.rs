//! The trajectory panel of a closed-loop figure: a view fitted to the paths and to the
//! obstacles near them (not to every obstacle of the scenario), and a layout that gives
//! that view the most room at equal scale. A long, flat course (the double lane change) is
//! drawn across the whole figure width above the time series; a course that runs mostly
//! along y keeps the tall left column beside them.

use super::svg::{figure_tagged, open_document, Panel};

/// Axis-aligned bounds (x0, x1, y0, y1) in metres.
pub type Bounds = (f64, f64, f64, f64);

/// Obstacles within this distance [m] of the paths' bounding box are drawn in full view.
pub const NEAR: f64 = 15.0;

/// Padding of a view: this fraction of its extent, at least [`MIN_PAD`] metres.
const PAD: f64 = 0.04;
const MIN_PAD: f64 = 2.0;

/// Width of the whole figure, and the panel margins of `svg::draw_panel` (left + right,
/// top + bottom), to compute the plot areas.
const FIG_W: f64 = 1320.0;
const MARGIN_W: f64 = 90.0;
const MARGIN_H: f64 = 70.0;

/// The view of a trajectory panel: the bounding box of the `paths` points (driven and
/// planned paths, the target), grown by the parts of obstacles that lie within `near` of
/// it, padded by 4 % (at least 2 m). Non-finite points (path separators) are skipped.
/// `None` when no path point is finite.
pub fn fit_view(paths: &[(f64, f64)], obstacles: &[Vec<(f64, f64)>], near: f64) -> Option<Bounds> {
    let mut b = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    let grow = |b: &mut Bounds, x: f64, y: f64| {
        *b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y));
    };
    for &(x, y) in paths.iter().filter(|(x, y)| x.is_finite() && y.is_finite()) {
        grow(&mut b, x, y);
    }
    if !b.0.is_finite() {
        return None;
    }
    let near_box = (b.0 - near, b.1 + near, b.2 - near, b.3 + near);
    let path_box = b;
    for poly in obstacles {
        let pts = poly.iter().filter(|(x, y)| x.is_finite() && y.is_finite());
        let ob = pts.fold((f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY), |o, &(x, y)| {
            (o.0.min(x), o.1.max(x), o.2.min(y), o.3.max(y))
        });
        // The obstacle's box clipped to the near box (a long wall adds only its near part).
        let clip = (ob.0.max(near_box.0), ob.1.min(near_box.1), ob.2.max(near_box.2), ob.3.min(near_box.3));
        if clip.0 <= clip.1 && clip.2 <= clip.3 {
            grow(&mut b, clip.0, clip.2);
            grow(&mut b, clip.1, clip.3);
        }
    }
    debug_assert!(b.0 <= path_box.0 && b.1 >= path_box.1);
    let pad = |lo: f64, hi: f64| {
        let p = (PAD * (hi - lo)).max(MIN_PAD);
        (lo - p, hi + p)
    };
    let (x0, x1) = pad(b.0, b.1);
    let (y0, y1) = pad(b.2, b.3);
    Some((x0, x1, y0, y1))
}

/// Where the trajectory panel goes and how large it is (pixels, margins included).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Across the whole figure width above the time series (else the left column).
    pub wide: bool,
    /// Panel width.
    pub w: f64,
    /// Panel height.
    pub h: f64,
}

impl Layout {
    /// The tall left column beside the stacked time series.
    pub const TALL: Layout = Layout { wide: false, w: 700.0, h: 900.0 };

    /// Pixels per metre of `view` at equal scale in this layout's plot area.
    pub fn scale(&self, view: Bounds) -> f64 {
        let (pw, ph) = (self.w - MARGIN_W, self.h - MARGIN_H);
        (pw / (view.1 - view.0)).min(ph / (view.3 - view.2))
    }
}

/// The layout for `view`: across the figure width (a panel 320-600 px high) when that
/// draws the view at a larger scale than the tall left column does, else the left column.
pub fn layout_for(view: Bounds) -> Layout {
    let (vw, vh) = (view.1 - view.0, view.3 - view.2);
    let plot_w = FIG_W - MARGIN_W;
    let h = (plot_w * vh / vw + MARGIN_H).clamp(320.0, 600.0);
    let wide = Layout { wide: true, w: FIG_W, h };
    if wide.scale(view) > Layout::TALL.scale(view) {
        wide
    } else {
        Layout::TALL
    }
}

/// The closed-loop figure: `traj` (its view fitted with [`fit_view`] by the caller) laid
/// out by [`layout_for`], and the three time-series panels of `series`.
pub fn run_layout(title: &str, traj: &Panel, series: &[Panel]) -> String {
    let layout = traj.view.map(layout_for).unwrap_or(Layout::TALL);
    let body = |svg: &str| svg.lines().skip(1).collect::<Vec<_>>().join("\n").replace("</svg>", "");
    let top = figure_tagged(title, std::slice::from_ref(traj), 1, layout.w, layout.h, "t");
    if layout.wide {
        // The time series in one row below; their figure's empty title row overlaps the gap.
        let below = figure_tagged("", series, series.len().max(1), FIG_W / series.len().max(1) as f64, 300.0, "s");
        let y = layout.h + 10.0;
        let mut out = open_document(FIG_W, y + 330.0);
        out.push_str(&format!(
            "<g>{}</g><g transform=\"translate(0,{y:.0})\">{}</g></svg>\n",
            body(&top),
            body(&below)
        ));
        out
    } else {
        // The time series in one column beside; more than three (pedal mode) lengthen the page.
        let right = figure_tagged("", series, 1, FIG_W - layout.w, 300.0, "s");
        let mut out = open_document(FIG_W, (300.0 * series.len() as f64 + 30.0).max(930.0));
        out.push_str(&format!(
            "<g>{}</g><g transform=\"translate({:.0},0)\">{}</g></svg>\n",
            body(&top),
            layout.w,
            body(&right)
        ));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<(f64, f64)> {
        vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    }

    /// A double-lane-change-like course along x: straight, 4 m to the left, back.
    fn lane_change() -> Vec<(f64, f64)> {
        (0..=160)
            .map(|i| {
                let x = -20.0 + f64::from(i);
                let y = if x < 15.0 {
                    0.0
                } else if x < 45.0 {
                    4.0 * (x - 15.0) / 30.0
                } else if x < 70.0 {
                    4.0
                } else if x < 95.0 {
                    4.0 * (95.0 - x) / 25.0
                } else {
                    0.0
                };
                (x, y)
            })
            .collect()
    }

    fn contains(v: Bounds, pts: &[(f64, f64)]) -> bool {
        pts.iter().all(|&(x, y)| v.0 <= x && x <= v.1 && v.2 <= y && y <= v.3)
    }

    #[test]
    fn the_view_holds_the_path_and_near_obstacles_and_little_else() {
        let path = lane_change();
        let near_walls = [rect(-30.0, -2.2, 160.0, -1.7), rect(-30.0, 6.0, 160.0, 6.5)];
        let far = rect(-10.0, 290.0, 10.0, 300.0);
        let view = fit_view(&path, &[near_walls[0].clone(), near_walls[1].clone(), far], NEAR).unwrap();
        assert!(contains(view, &path), "the whole driven path is in view: {view:?}");
        assert!(contains(view, &near_walls[0]) && contains(view, &near_walls[1]), "the walls beside it too");
        assert!(view.3 < 20.0, "the obstacle 290 m away is not: {view:?}");
        // Along the long axis: the walls' 190 m plus the padding, no more.
        let needed = 190.0;
        assert!(view.1 - view.0 <= needed * (1.0 + 2.0 * PAD) + 1e-9, "{view:?}");
        // Across: the walls' 8.7 m plus the 2 m minimum padding each side.
        assert!(view.3 - view.2 <= 8.7 + 2.0 * MIN_PAD + 1e-9, "{view:?}");
    }

    #[test]
    fn a_long_obstacle_adds_only_its_part_near_the_path() {
        let path: Vec<(f64, f64)> = (0..=100).map(|i| (0.0, 2.0 * f64::from(i))).collect();
        let wall = rect(-3000.0, 50.0, 3000.0, 55.0);
        let view = fit_view(&path, &[wall], NEAR).unwrap();
        assert!(contains(view, &path));
        assert!(view.0 >= -NEAR - 2.0 * MIN_PAD && view.1 <= NEAR + 2.0 * MIN_PAD, "clipped to the near box: {view:?}");
        assert!(fit_view(&[(f64::NAN, 1.0)], &[], NEAR).is_none());
    }

    #[test]
    fn a_flat_course_is_drawn_across_the_figure_at_a_larger_scale() {
        let path = lane_change();
        let view = fit_view(&path, &[rect(-30.0, -2.2, 160.0, -1.7), rect(-30.0, 6.0, 160.0, 6.5)], NEAR).unwrap();
        let layout = layout_for(view);
        assert!(layout.wide, "{layout:?}");
        // The scale that was the problem: the tall column draws this course at about 3 px/m.
        let (tall, wide) = (Layout::TALL.scale(view), layout.scale(view));
        assert!(tall < 3.5 && wide > 1.8 * tall, "{tall:.2} -> {wide:.2} px/m");
        // A course that runs along y keeps the tall column.
        let along_y: Vec<(f64, f64)> = path.iter().map(|&(x, y)| (y, x)).collect();
        let view_y = fit_view(&along_y, &[], NEAR).unwrap();
        assert_eq!(layout_for(view_y), Layout::TALL);
        assert!(contains(view_y, &along_y));
    }

    #[test]
    fn both_layouts_make_one_well_formed_figure() {
        let line = super::super::svg::Series::new("", vec![0.0, 1.0], vec![0.0, 1.0]);
        let series = vec![Panel { title: "a".into(), series: vec![line], ..Default::default() }; 3];
        for path in [lane_change(), lane_change().iter().map(|&(x, y)| (y, x)).collect()] {
            let (x, y): (Vec<f64>, Vec<f64>) = path.iter().copied().unzip();
            let traj = Panel {
                title: "traj".into(),
                series: vec![super::super::svg::Series::new("driven", x, y)],
                equal_aspect: true,
                view: fit_view(&path, &[], NEAR),
                ..Default::default()
            };
            let svg = run_layout("run", &traj, &series);
            assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
            assert_eq!(svg.matches("<svg").count(), 1, "one document");
            assert!(svg.contains(">traj<") && svg.matches(">a<").count() == 3);
            assert!(resvg::usvg::Tree::from_str(&svg, &resvg::usvg::Options::default()).is_ok(), "valid SVG");
        }
    }
}
