//! The safe region of a scan as a star polygon (Section 4.3, Fig. 4.2): its vertices and
//! the classification of every edge as obstacle boundary, opening or hypothetical opening.

use super::geom::{signed_area, P2};
use super::lidar::Scan;
use serde::{Deserialize, Serialize};

/// What a boundary segment of the safe region is (Fig. 4.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum EdgeKind {
    /// LIDAR data segment along an obstacle ('obstacle boundary').
    Obstacle,
    /// Maximum-range segment: a direction free of obstacles ('opening').
    Opening,
    /// Laser shadow line along a ray behind an obstacle ('hypothetical opening').
    HypotheticalOpening,
    /// The sensor's field-of-view line through the LIDAR (the 0 and 180 degree rays up
    /// to their first return). The vehicle sits on it, so the margin never moves it.
    Base,
    /// A cut between two sub-regions made by the partition (not part of the boundary).
    Partition,
}

/// A closed polygon, counter-clockwise, with the kind of each edge
/// (`kinds[i]` is the edge from `vertices[i]` to `vertices[i + 1]`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BoundaryPolygon {
    pub vertices: Vec<P2>,
    pub kinds: Vec<EdgeKind>,
}

impl BoundaryPolygon {
    pub fn len(&self) -> usize {
        self.vertices.len()
    }
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }
    pub fn area(&self) -> f64 {
        signed_area(&self.vertices)
    }
    /// Edge i as (start, end, kind).
    pub fn edge(&self, i: usize) -> (P2, P2, EdgeKind) {
        let n = self.vertices.len();
        (self.vertices[i], self.vertices[(i + 1) % n], self.kinds[i])
    }
    /// Drop zero-length edges, keeping the kinds consistent.
    pub fn dedup(&mut self, eps: f64) {
        let n = self.vertices.len();
        if n == 0 {
            return;
        }
        let mut v = Vec::with_capacity(n);
        let mut k = Vec::with_capacity(n);
        for i in 0..n {
            let p = self.vertices[i];
            let q = self.vertices[(i + 1) % n];
            if p.dist(q) <= eps {
                continue;
            }
            v.push(p);
            k.push(self.kinds[i]);
        }
        self.vertices = v;
        self.kinds = k;
    }
}

/// Parameters of the depth-discontinuity test that splits obstacle chains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChainBreak {
    /// Range jump (m) between neighbouring returns that always separates two chains.
    pub distance: f64,
    /// Largest incidence angle (rad) at which a surface is still followed as one chain:
    /// the allowed jump grows by r * epsilon * tan(max_incidence).
    pub max_incidence: f64,
}

impl Default for ChainBreak {
    fn default() -> Self {
        Self { distance: 1.0, max_incidence: 80f64.to_radians() }
    }
}

/// Build the star polygon of a scan (Fig. 1.8b, Fig. 4.2).
///
/// Vertices run counter-clockwise: the LIDAR origin, then the ray end points from the
/// 0-degree ray (right of the heading) to the 180-degree ray. Where a return is followed
/// by a farther one (or by no return), the shadow is drawn along the farther ray from the
/// nearer range outwards, so the unseen wedge behind the nearer obstacle stays outside.
pub fn star_polygon(scan: &Scan, brk: &ChainBreak) -> BoundaryPolygon {
    let n = scan.len();
    let mut vertices = vec![scan.origin];
    let mut kinds = vec![EdgeKind::Base];
    if n == 0 {
        return BoundaryPolygon::default();
    }
    let eps = scan.resolution();
    let at = |k: usize, r: f64| scan.origin.plus(P2::polar(scan.angle(k)).scale(r));
    vertices.push(scan.point(0));
    for i in 0..n.saturating_sub(1) {
        let (ri, rj) = (scan.ranges[i], scan.ranges[i + 1]);
        let (hi, hj) = (scan.hit[i], scan.hit[i + 1]);
        let p_next = scan.point(i + 1);
        match (hi, hj) {
            (false, false) => {
                kinds.push(EdgeKind::Opening);
                vertices.push(p_next);
            }
            (true, true) => {
                let jump = (rj - ri).abs();
                let allowed = brk.distance + ri.min(rj) * eps.tan() * brk.max_incidence.tan();
                if jump <= allowed {
                    kinds.push(EdgeKind::Obstacle);
                    vertices.push(p_next);
                } else if ri < rj {
                    kinds.push(EdgeKind::Obstacle);
                    vertices.push(at(i + 1, ri));
                    kinds.push(EdgeKind::HypotheticalOpening);
                    vertices.push(p_next);
                } else {
                    kinds.push(EdgeKind::HypotheticalOpening);
                    vertices.push(at(i, rj));
                    kinds.push(EdgeKind::Obstacle);
                    vertices.push(p_next);
                }
            }
            (true, false) => {
                kinds.push(EdgeKind::Obstacle);
                vertices.push(at(i + 1, ri));
                kinds.push(EdgeKind::HypotheticalOpening);
                vertices.push(p_next);
            }
            (false, true) => {
                kinds.push(EdgeKind::HypotheticalOpening);
                vertices.push(at(i, rj));
                kinds.push(EdgeKind::Obstacle);
                vertices.push(p_next);
            }
        }
    }
    kinds.push(EdgeKind::Base);
    let mut poly = BoundaryPolygon { vertices, kinds };
    poly.dedup(1e-9);
    poly
}
