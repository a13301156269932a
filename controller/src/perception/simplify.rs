//! Ramer-Douglas-Peucker simplification of the obstacle chains of the safe polygon
//! (Section 4.2, Fig. 4.1), and of the opening arcs; hypothetical openings are kept.

use super::geom::{point_segment_distance, P2};
use super::polygon::{BoundaryPolygon, EdgeKind};

/// Indices of the points of `pts` that RDP keeps with tolerance `tol` (first and last
/// always kept). Iterative, so long chains cannot overflow the stack.
pub fn rdp_indices(pts: &[P2], tol: f64) -> Vec<usize> {
    let n = pts.len();
    if n <= 2 {
        return (0..n).collect();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0usize, n - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (mut dmax, mut imax) = (-1.0, a);
        for (i, p) in pts.iter().enumerate().take(b).skip(a + 1) {
            let d = point_segment_distance(*p, pts[a], pts[b]);
            if d > dmax {
                dmax = d;
                imax = i;
            }
        }
        if dmax > tol {
            keep[imax] = true;
            stack.push((a, imax));
            stack.push((imax, b));
        }
    }
    (0..n).filter(|&i| keep[i]).collect()
}

/// Simplify every maximal run of obstacle edges with RDP (tolerance `tol`, metres).
pub fn simplify_obstacle_chains(poly: &BoundaryPolygon, tol: f64) -> BoundaryPolygon {
    simplify_chains(poly, EdgeKind::Obstacle, tol)
}

/// Simplify every maximal run of opening edges (the max-range arc, Fig. 4.2). The chords
/// of an arc lie inside it, so the region only loses a sliver at the arc (at most `tol`
/// deep); the thesis bounds OP sectors by the horizon, not by these chords (Section 4.4).
pub fn simplify_opening_chains(poly: &BoundaryPolygon, tol: f64) -> BoundaryPolygon {
    simplify_chains(poly, EdgeKind::Opening, tol)
}

/// RDP on every maximal run of edges of kind `kind`, keeping the run end points.
pub fn simplify_chains(poly: &BoundaryPolygon, kind: EdgeKind, tol: f64) -> BoundaryPolygon {
    let n = poly.len();
    if n < 4 || tol.is_nan() || tol <= 0.0 {
        return poly.clone();
    }
    // Start at a vertex that begins a non-obstacle edge, so no chain wraps around.
    let Some(start) = (0..n).find(|&i| poly.kinds[i] != kind) else {
        // A closed obstacle ring (cannot come from a scan): simplify as one chain.
        let mut ring = poly.vertices.clone();
        ring.push(poly.vertices[0]);
        let idx = rdp_indices(&ring, tol);
        let vertices: Vec<P2> = idx[..idx.len() - 1].iter().map(|&i| ring[i]).collect();
        let kinds = vec![kind; vertices.len()];
        return BoundaryPolygon { vertices, kinds };
    };
    let mut vertices = Vec::with_capacity(n);
    let mut kinds = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        let i = (start + k) % n;
        if poly.kinds[i] != kind {
            vertices.push(poly.vertices[i]);
            kinds.push(poly.kinds[i]);
            k += 1;
            continue;
        }
        // Chain of obstacle edges from vertex i.
        let mut chain = vec![poly.vertices[i]];
        let mut m = k;
        while m < n && poly.kinds[(start + m) % n] == kind {
            chain.push(poly.vertices[(start + m + 1) % n]);
            m += 1;
        }
        let idx = rdp_indices(&chain, tol);
        for &c in &idx[..idx.len() - 1] {
            vertices.push(chain[c]);
            kinds.push(kind);
        }
        k = m;
    }
    BoundaryPolygon { vertices, kinds }
}
