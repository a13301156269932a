//! Safety margin l_SM (Section 4.3, Fig. 4.3): openings (and the sensor base line) are
//! first pushed out by l_SM, then the whole polygon is offset inwards by l_SM with the
//! i_overlay offsetting engine, so only obstacle boundaries and hypothetical openings
//! end up shrunk. If the offset splits the polygon, the piece the vehicle can enter is kept.

use super::geom::{clean_ring, line_intersection, point_segment_distance, signed_area, P2};
use super::polygon::{BoundaryPolygon, EdgeKind};
use i_overlay::mesh::float::outline::offset::OutlineOffset;
use i_overlay::mesh::float::style::{LineJoin, OutlineStyle};

/// Result of the margin step.
#[derive(Debug, Clone, Default)]
pub struct MarginResult {
    /// The margin polygon (counter-clockwise, edge kinds recovered), empty if nothing is left.
    pub polygon: BoundaryPolygon,
    /// Distance from the LIDAR origin to the kept piece (0 when the vehicle is on its boundary).
    pub start_gap: f64,
    /// How many pieces the offset produced before the vehicle's piece was chosen.
    pub pieces: usize,
}

fn keeps_position(k: EdgeKind) -> bool {
    matches!(k, EdgeKind::Opening | EdgeKind::Base)
}

/// Push the openings and the base line outwards by `d`, leaving the other edges on their lines.
pub fn expand_openings(poly: &BoundaryPolygon, d: f64) -> BoundaryPolygon {
    let n = poly.len();
    if n < 3 {
        return poly.clone();
    }
    let ccw = signed_area(&poly.vertices) >= 0.0;
    let off = |i: usize| -> (P2, P2) {
        let (a, b, k) = poly.edge(i);
        let u = b.minus(a);
        let l = u.norm().max(1e-300);
        // Outward normal of a counter-clockwise polygon is the right normal.
        let nrm = if ccw { P2::new(u.y / l, -u.x / l) } else { P2::new(-u.y / l, u.x / l) };
        let s = if keeps_position(k) { d } else { 0.0 };
        (a.plus(nrm.scale(s)), b.plus(nrm.scale(s)))
    };
    let mut vertices = Vec::with_capacity(n + 8);
    let mut kinds = Vec::with_capacity(n + 8);
    for j in 0..n {
        let i = (j + n - 1) % n;
        let (a0, a1) = off(i);
        let (b0, b1) = off(j);
        let moved = keeps_position(poly.kinds[i]) || keeps_position(poly.kinds[j]);
        let v = poly.vertices[j];
        let p = if moved { line_intersection(a0, a1, b0, b1) } else { Some(v) };
        match p {
            Some(p) if p.dist(v) <= 4.0 * d + 1e-9 => {
                vertices.push(p);
                kinds.push(poly.kinds[j]);
            }
            _ => {
                // Parallel (or nearly) neighbours: step between the two offset lines.
                vertices.push(a1);
                kinds.push(poly.kinds[i]);
                vertices.push(b0);
                kinds.push(poly.kinds[j]);
            }
        }
    }
    // A step (a1 -> b0) between parallel neighbours carries the kind of the edge before it.
    let mut out = BoundaryPolygon { vertices, kinds };
    out.dedup(1e-9);
    out
}

/// Apply the safety margin `l_sm` to the (simplified) safe polygon. `origin` is the
/// LIDAR position: the kept piece is the one nearest to it.
pub fn apply_margin(poly: &BoundaryPolygon, l_sm: f64, origin: P2) -> MarginResult {
    if poly.len() < 3 || poly.area().abs() < 1e-9 {
        return MarginResult::default();
    }
    let d = if l_sm.is_finite() { l_sm.max(0.0) } else { 0.0 };
    let expanded = expand_openings(poly, d);
    let rings: Vec<Vec<P2>> = if d == 0.0 {
        vec![expanded.vertices.clone()]
    } else {
        let path: Vec<[f64; 2]> = expanded.vertices.iter().map(|p| p.to_array()).collect();
        // Miter joins keep straight edges (fewer vertices, exact corners at the convex
        // vertices); at reflex vertices a miter lies outside the l_SM disc, so it is safe.
        let style = OutlineStyle::new(-d).line_join(LineJoin::Miter(0.01 * std::f64::consts::PI));
        let shapes = path.outline(&style);
        shapes
            .into_iter()
            .filter_map(|shape| shape.into_iter().next())
            .map(|c| c.into_iter().map(P2::from).collect::<Vec<P2>>())
            .filter(|c| c.len() >= 3 && signed_area(c).abs() > 1e-9)
            .collect()
    };
    if rings.is_empty() {
        return MarginResult::default();
    }
    let pieces = rings.len();
    let dist = |r: &Vec<P2>| super::geom::distance_to_boundary(origin, r);
    let mut best = 0;
    for (i, r) in rings.iter().enumerate() {
        if dist(r) < dist(&rings[best]) {
            best = i;
        }
    }
    let mut ring = rings[best].clone();
    if signed_area(&ring) < 0.0 {
        ring.reverse();
    }
    // The offset engine rounds to its integer grid: put the LIDAR vertex back exactly on
    // the origin, so the vehicle is on the boundary and polar apexes match.
    for v in ring.iter_mut() {
        if v.dist(origin) < 1e-4 {
            *v = origin;
        }
    }
    // Turns below 1e-6 rad (under 0.1 mm of deviation over 100 m) are rounding of the
    // offset engine, not geometry: dropping them keeps the partition free of slivers.
    let keep = clean_ring(&ring, 1e-9, 1e-6);
    let mut ring: Vec<P2> = keep.iter().map(|&i| ring[i]).collect();
    let start_gap = super::geom::distance_to_boundary(origin, &ring);
    let mut kinds = recover_kinds(&ring, &expanded, d);
    // Keep the LIDAR as a vertex when it is on the boundary (the cleaning above drops it
    // as a straight vertex of the base line): the partition may then cut from it.
    if start_gap <= 1e-6 && !ring.iter().any(|v| v.dist(origin) <= 1e-9) {
        let n = ring.len();
        let e = (0..n)
            .min_by(|&a, &b| {
                let da = point_segment_distance(origin, ring[a], ring[(a + 1) % n]);
                let db = point_segment_distance(origin, ring[b], ring[(b + 1) % n]);
                da.total_cmp(&db)
            })
            .unwrap_or(0);
        // The foot of the LIDAR on that edge (within a micrometre of it): straight on.
        let (a, b) = (ring[e], ring[(e + 1) % n]);
        let u = b.minus(a);
        let t = (origin.minus(a).dot(u) / u.dot(u).max(1e-300)).clamp(0.0, 1.0);
        let foot = a.plus(u.scale(t));
        if foot.dist(a) > 1e-9 && foot.dist(b) > 1e-9 {
            ring.insert(e + 1, foot);
            kinds.insert(e + 1, kinds[e]);
        }
    }
    MarginResult { polygon: BoundaryPolygon { vertices: ring, kinds }, start_gap, pieces }
}

/// Give every edge of the offset ring the kind of the source edge it was offset from:
/// the source edge whose line, moved inwards by `d`, carries it. Join edges (no such
/// source) take the kind of the nearest source edge.
fn recover_kinds(ring: &[P2], src: &BoundaryPolygon, d: f64) -> Vec<EdgeKind> {
    let n = ring.len();
    let m = src.len();
    let mut kinds = Vec::with_capacity(n);
    for i in 0..n {
        let a = ring[i];
        let b = ring[(i + 1) % n];
        let mid = a.lerp(b, 0.5);
        let u = b.minus(a);
        let lu = u.norm().max(1e-300);
        let mut best: Option<(f64, EdgeKind)> = None;
        let mut nearest: (f64, EdgeKind) = (f64::INFINITY, EdgeKind::Obstacle);
        for j in 0..m {
            let (p, q, k) = src.edge(j);
            let v = q.minus(p);
            let lv = v.norm();
            if lv <= 0.0 {
                continue;
            }
            let seg_d = point_segment_distance(mid, p, q);
            if seg_d < nearest.0 {
                nearest = (seg_d, k);
            }
            let par = u.cross(v) / (lu * lv);
            if par.abs() > 1e-4 || u.dot(v) <= 0.0 {
                continue;
            }
            // Signed distance of the midpoint to the source line (left = inside).
            let sd = v.cross(mid.minus(p)) / lv;
            let err = (sd - d).abs();
            let t = mid.minus(p).dot(v) / (lv * lv);
            let slack = (d + 1e-6) / lv;
            if err < 1e-5 * (1.0 + d) && t >= -slack && t <= 1.0 + slack && best.is_none_or(|(e, _)| err < e) {
                best = Some((err, k));
            }
        }
        kinds.push(best.map(|(_, k)| k).unwrap_or(nearest.1));
    }
    kinds
}
