//! Optimal convex partition without Steiner points (Section 4.4, ref. [104]): the
//! minimum number of convex pieces whose edges are polygon edges or diagonals.
//!
//! Dynamic programme over diagonals in the style of Keil (1985) / Keil & Snoeyink:
//! W(i, j) is the optimum for the sub-polygon v_i..v_j closed by the chord (i, j); the
//! piece that owns the chord is a convex chain i = q_0 < q_1 < ... < q_m = j, so
//! W(i, j) = 1 + min sum W(q_t, q_t+1) over convex chains (W of a polygon edge is 0).
//! Only diagonals with a reflex end point are used: a diagonal joining two convex
//! vertices can always be removed from a partition (the merged piece stays convex),
//! so the optimum is unchanged and the search shrinks from O(n^2) to O(r n) chords.

use crate::perception::geom::{orient, point_segment_distance, segments_cross_properly, turn_sin, P2};

/// Convexity tolerance on the sine of a turn angle.
pub const TURN_TOL: f64 = 1e-9;
/// Largest polygon the exact programme is run on; larger ones fall back to polar.
pub const MAX_VERTICES: usize = 400;

/// Lexicographic cost: number of pieces, then total diagonal length. The second key
/// only breaks ties between optimal partitions, in favour of short cuts and so of
/// compact pieces (no long slivers along the base line).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
struct Cost {
    pieces: u32,
    len: f64,
}

const INF: Cost = Cost { pieces: u32::MAX / 4, len: 0.0 };
const ZERO: Cost = Cost { pieces: 0, len: 0.0 };

impl Cost {
    fn finite(self) -> bool {
        self.pieces < INF.pieces
    }
    fn plus(self, o: Cost) -> Cost {
        Cost { pieces: self.pieces + o.pieces, len: self.len + o.len }
    }
}

struct Diagonals {
    n: usize,
    valid: Vec<bool>,
}

impl Diagonals {
    fn ok(&self, i: usize, j: usize) -> bool {
        self.valid[i * self.n + j]
    }
}

fn is_reflex(p: &[P2], i: usize) -> bool {
    let n = p.len();
    turn_sin(p[(i + n - 1) % n], p[i], p[(i + 1) % n]) < -TURN_TOL
}

/// Is `q` strictly inside the interior cone of vertex i (counter-clockwise polygon)?
fn in_cone(p: &[P2], i: usize, q: P2) -> bool {
    let n = p.len();
    let a = p[(i + n - 1) % n];
    let v = p[i];
    let b = p[(i + 1) % n];
    let scale = |x: P2, y: P2| (x.dist(y) * v.dist(q)).max(1e-300);
    let l = orient(a, v, q) / scale(a, v) > TURN_TOL;
    let r = orient(v, b, q) / scale(v, b) > TURN_TOL;
    if is_reflex(p, i) {
        l || r
    } else {
        l && r
    }
}

fn diagonals(p: &[P2], reflex: &[bool], extra: &[usize]) -> Diagonals {
    let n = p.len();
    let mut valid = vec![false; n * n];
    let bb: Vec<[f64; 4]> = (0..n)
        .map(|k| {
            let (a, b) = (p[k], p[(k + 1) % n]);
            [a.x.min(b.x), a.y.min(b.y), a.x.max(b.x), a.y.max(b.y)]
        })
        .collect();
    for i in 0..n {
        for j in (i + 2)..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            if !(reflex[i] || reflex[j] || extra.contains(&i) || extra.contains(&j)) {
                continue;
            }
            if !in_cone(p, i, p[j]) || !in_cone(p, j, p[i]) {
                continue;
            }
            let len = p[i].dist(p[j]);
            let (pi, pj) = (p[i], p[j]);
            let db = [pi.x.min(pj.x), pi.y.min(pj.y), pi.x.max(pj.x), pi.y.max(pj.y)];
            let mut ok = true;
            for k in 0..n {
                let e = &bb[k];
                let tol = 1e-9 * len.max(1.0);
                if e[0] > db[2] + tol || e[2] < db[0] - tol || e[1] > db[3] + tol || e[3] < db[1] - tol {
                    continue;
                }
                let k1 = (k + 1) % n;
                if k != i && k != j && point_segment_distance(p[k], p[i], p[j]) <= 1e-9 * len.max(1.0) {
                    ok = false;
                    break;
                }
                if k == i || k == j || k1 == i || k1 == j {
                    continue;
                }
                if segments_cross_properly(p[i], p[j], p[k], p[k1], 0.0) {
                    ok = false;
                    break;
                }
            }
            if ok {
                valid[i * n + j] = true;
                valid[j * n + i] = true;
            }
        }
    }
    Diagonals { n, valid }
}

/// Minimum convex partition of a simple counter-clockwise polygon. Returns the pieces as
/// lists of vertex indices (counter-clockwise), or `None` for fewer than 3 vertices or
/// more than [`MAX_VERTICES`].
pub fn convex_partition(p: &[P2]) -> Option<Vec<Vec<usize>>> {
    convex_partition_with(p, &[])
}

/// As [`convex_partition`], also allowing diagonals from the vertices in `extra` (the
/// LIDAR vertex, a straight vertex on the base line): the count stays optimal, and the
/// tie-break can then cut from the vehicle instead of leaving a strip along the base.
pub fn convex_partition_with(p: &[P2], extra: &[usize]) -> Option<Vec<Vec<usize>>> {
    let n = p.len();
    if !(3..=MAX_VERTICES).contains(&n) {
        return None;
    }
    let reflex: Vec<bool> = (0..n).map(|i| is_reflex(p, i)).collect();
    if !reflex.iter().any(|&r| r) {
        return Some(vec![(0..n).collect()]);
    }
    let dg = diagonals(p, &reflex, extra);
    let chord = |i: usize, j: usize| j == i + 1 || dg.ok(i, j);
    // Unit directions and lengths of all vertex pairs: the turn tests of the programme
    // become one cross product each.
    let mut unit = vec![P2::default(); n * n];
    let mut len = vec![0.0; n * n];
    for a in 0..n {
        for b in 0..n {
            if a != b {
                let u = p[b].minus(p[a]);
                let l = u.norm();
                len[a * n + b] = l;
                unit[a * n + b] = if l > 0.0 { u.scale(1.0 / l) } else { u };
            }
        }
    }
    let turn = |a: usize, b: usize, c: usize| unit[a * n + b].cross(unit[b * n + c]);
    // Cost of using chord (a, b) as a side of a piece: the sub-polygon below it, plus
    // the chord's own length if it is a diagonal.
    let side = |w: &[Cost], a: usize, b: usize| -> Cost {
        let c = w[a * n + b];
        if b > a + 1 {
            Cost { pieces: c.pieces, len: c.len + len[a * n + b] }
        } else {
            c
        }
    };
    // Successors of b among chords (b, c), c > b.
    let succ: Vec<Vec<usize>> = (0..n).map(|b| ((b + 1)..n).filter(|&c| chord(b, c)).collect()).collect();
    let mut w = vec![INF; n * n];
    let mut chain_of: Vec<Vec<u16>> = vec![Vec::new(); n * n];
    for i in 0..n - 1 {
        w[i * n + i + 1] = ZERO;
    }
    // Work arrays for the chain programme of one chord, indexed by (a, b) local to i.
    let mut d = vec![INF; n * n];
    let mut par = vec![u16::MAX; n * n];
    // preds[b - i]: the a with a finite state (a, b), so empty states are never scanned.
    let mut preds: Vec<Vec<u16>> = vec![Vec::new(); n];
    for gap in 2..n {
        for i in 0..(n - gap) {
            let j = i + gap;
            let root = i == 0 && j == n - 1;
            if !root && !dg.ok(i, j) {
                continue;
            }
            let m = gap + 1; // local vertices i..=j
            for x in d.iter_mut().take(m * m) {
                *x = INF;
            }
            for pl in preds.iter_mut().take(m) {
                pl.clear();
            }
            for &b in &succ[i] {
                if b >= j {
                    break;
                }
                if turn(j, i, b) >= -TURN_TOL {
                    let cost = side(&w, i, b);
                    let s = b - i; // state (a = i, b)
                    if cost < d[s] {
                        if !d[s].finite() {
                            preds[b - i].push(i as u16);
                        }
                        d[s] = cost;
                        par[s] = u16::MAX;
                    }
                }
            }
            let mut best = INF;
            let mut best_a = usize::MAX;
            for b in (i + 1)..j {
                let pl = std::mem::take(&mut preds[b - i]);
                for &a in &pl {
                    let a = a as usize;
                    let s = (b - i) + (a - i) * m;
                    let cur = d[s];
                    if !cur.finite() {
                        continue;
                    }
                    for &c in &succ[b] {
                        if c > j {
                            break;
                        }
                        if turn(a, b, c) < -TURN_TOL {
                            continue;
                        }
                        if c == j {
                            if turn(b, j, i) >= -TURN_TOL {
                                let tot = cur.plus(side(&w, b, j));
                                if tot < best {
                                    best = tot;
                                    best_a = b;
                                    // remember the predecessor of b in a dedicated slot
                                    par[(j - i) + (b - i) * m] = a as u16;
                                }
                            }
                            continue;
                        }
                        let tot = cur.plus(side(&w, b, c));
                        let t = (c - i) + (b - i) * m;
                        if tot < d[t] {
                            if !d[t].finite() {
                                preds[c - i].push(b as u16);
                            }
                            d[t] = tot;
                            par[t] = a as u16;
                        }
                    }
                }
                preds[b - i] = pl;
            }
            if !best.finite() {
                continue;
            }
            w[i * n + j] = Cost { pieces: best.pieces + 1, len: best.len };
            // Recover the chain i .. best_a, j.
            let mut chain = vec![j as u16];
            let (mut a, mut b) = (par[(j - i) + (best_a - i) * m] as usize, best_a);
            chain.push(b as u16);
            while b != i {
                let s = (b - i) + (a - i) * m;
                let pa = par[s];
                chain.push(a as u16);
                b = a;
                if pa == u16::MAX {
                    break;
                }
                a = pa as usize;
            }
            chain.reverse();
            chain_of[i * n + j] = chain;
        }
    }
    if !w[n - 1].finite() {
        return None;
    }
    let mut pieces = Vec::new();
    let mut stack = vec![(0usize, n - 1)];
    while let Some((i, j)) = stack.pop() {
        let chain = &chain_of[i * n + j];
        if chain.len() < 3 {
            return None;
        }
        let piece: Vec<usize> = chain.iter().map(|&x| x as usize).collect();
        for t in 0..piece.len() - 1 {
            if piece[t + 1] > piece[t] + 1 {
                stack.push((piece[t], piece[t + 1]));
            }
        }
        pieces.push(piece);
    }
    Some(pieces)
}
