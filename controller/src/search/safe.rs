//! The safe region of (B.11)-(B.12): the LIDAR's star polygon, simplified, shrunk by the
//! safety margin l_SM (Ch. 4 pipeline up to Fig. 4.3, without the partition the NLMPC
//! needs), and a point-in-polygon test for the predicted front-centre points.

use crate::perception::geom::point_in_polygon;
use crate::perception::{margin, polygon, simplify, PerceptionParams, Scan, P2};

/// The margin polygon of one scan.
#[derive(Clone, Debug)]
pub struct SafePolygon {
    vertices: Vec<P2>,
    origin: P2,
    /// Points farther than this from the LIDAR are judged at this distance [m].
    judged_within: f64,
    lo: P2,
    hi: P2,
}

impl SafePolygon {
    /// From a scan with the perception settings `params` (their safety margin is l_SM);
    /// `range_slack` as in [`super::SearchConfig::range_slack`].
    pub fn from_scan(scan: &Scan, params: &PerceptionParams, range_slack: f64) -> Self {
        let star = polygon::star_polygon(scan, &params.chain_break);
        let s = simplify::simplify_obstacle_chains(&star, params.tolerance(scan.noise));
        let s = simplify::simplify_opening_chains(&s, params.opening_tolerance.max(0.0));
        let l_sm = if params.safety_margin.is_finite() { params.safety_margin.max(0.0) } else { 0.0 };
        let m = margin::apply_margin(&s, l_sm, scan.origin);
        Self::from_vertices(m.polygon.vertices, scan.origin, scan.range - range_slack.max(0.0))
    }

    /// From the vertices of a closed polygon (counter-clockwise or not), the LIDAR position
    /// and the distance beyond which points are pulled back radially.
    pub fn from_vertices(vertices: Vec<P2>, origin: P2, judged_within: f64) -> Self {
        let lo =
            vertices.iter().fold(P2::new(f64::INFINITY, f64::INFINITY), |a, p| P2::new(a.x.min(p.x), a.y.min(p.y)));
        let hi = vertices
            .iter()
            .fold(P2::new(f64::NEG_INFINITY, f64::NEG_INFINITY), |a, p| P2::new(a.x.max(p.x), a.y.max(p.y)));
        Self { vertices, origin, judged_within: judged_within.max(0.0), lo, hi }
    }

    /// Is the front-centre point (x, y) safe (B.12)?
    pub fn contains(&self, x: f64, y: f64) -> bool {
        if self.vertices.len() < 3 {
            return false;
        }
        let mut p = P2::new(x, y);
        let r = p.dist(self.origin);
        if r > self.judged_within && r > 0.0 {
            p = self.origin.lerp(p, self.judged_within / r);
        }
        p.x >= self.lo.x
            && p.x <= self.hi.x
            && p.y >= self.lo.y
            && p.y <= self.hi.y
            && point_in_polygon(p, &self.vertices)
    }

    pub fn vertices(&self) -> &[P2] {
        &self.vertices
    }
}
