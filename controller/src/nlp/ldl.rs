//! Sparse LDL^T without pivoting on a fixed pattern, for the interior point's KKT matrix.
//!
//! The up-looking algorithm of Davis's LDL (T. A. Davis, "Algorithm 849: a concise sparse
//! Cholesky factorization package", ACM TOMS 31(4), 2005), with everything that depends only
//! on the pattern done once: the fill-reducing ordering (AMD, from faer), the elimination
//! tree, the pattern of every row of L in increasing column order (a topological order) and
//! the position of every entry of L. A numeric factorisation is then two tight loops over precomputed indices: no
//! elimination-tree walks and no permutation of the matrix (the caller's values are
//! scattered straight into permuted order by a precomputed map). The KKT matrix is
//! refactorised after every inertia correction of every iteration, so this is the solver's
//! inner loop.
//!
//! The rows of a wide fundamental supernode (the dense LGR phase blocks: on the Ch. 6 KKT
//! matrix six supernodes of 8 to 61 columns carry two thirds of the multiply-adds) are done
//! as runs over contiguous columns: the updates then run over contiguous rows of y and of L,
//! which the compiler vectorises, instead of one indexed entry at a time. Each row's columns
//! are processed in increasing order (a topological order of the elimination tree).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::amd;
use faer::sparse::SymbolicSparseColMatRef;

/// Counts of positive, negative and zero pivots of D.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Inertia {
    pub pos: usize,
    pub neg: usize,
    pub zero: usize,
}

#[derive(Clone)]
pub(crate) struct Ldl {
    n: usize,
    /// perm[new] = old.
    perm: Vec<usize>,
    /// Upper-triangle CSC pattern of the permuted matrix: column pointers and rows.
    cp: Vec<usize>,
    ci: Vec<usize>,
    /// Position in the permuted values of each entry of the caller's upper CSC values.
    scatter: Vec<usize>,
    /// Row patterns of L (rows k: `rows[rp[k]..rp[k+1]]`, increasing columns) and, for each of
    /// those entries (k, j), the position of L[k, j] in column j's storage.
    rp: Vec<usize>,
    rows: Vec<usize>,
    lpos: Vec<usize>,
    /// Column pointers, row indices and values of the strict lower part of L.
    lp: Vec<usize>,
    li: Vec<u32>,
    lx: Vec<f64>,
    /// Per column j, how many of its first entries are the contiguous rows j+1, j+2, ...
    /// (the solves run over those without index loads).
    contig: Vec<u32>,
    d: Vec<f64>,
    /// 1 / d, so the row loop multiplies instead of dividing.
    dinv: Vec<f64>,
    cx: Vec<f64>,
    y: Vec<f64>,
    /// The numeric work of every row k, in increasing column order (a valid topological
    /// order: a column's parent in the elimination tree is a later column):
    /// `ops[op_ptr[k]..op_ptr[k+1]]`, each either a single column (j, position of L[k, j]) or,
    /// with `RUN` set in the first entry, a run over a wide supernode (index into `runs`).
    op_ptr: Vec<usize>,
    ops: Vec<(u32, u32)>,
    runs: Vec<Run>,
    /// Scratch for the updates of a run to the rows below its supernode.
    t: Vec<f64>,
}

/// Count pivot `dk` in `inertia`; `None` (numerical failure) when it is not finite.
fn record_pivot(inertia: &mut Inertia, dk: f64) -> Option<()> {
    if !dk.is_finite() {
        return None;
    }
    if dk > 0.0 {
        inertia.pos += 1;
    } else if dk < 0.0 {
        inertia.neg += 1;
    } else {
        inertia.zero += 1;
    }
    Some(())
}

/// Marks a run in [`Ldl::ops`].
const RUN: u32 = 1 << 31;

/// Narrowest fundamental supernode whose columns a row treats as one dense run.
const WIDE_SUPERNODE: usize = 16;

/// Row k's entries in the columns s..=e of a wide fundamental supernode (column j's rows are
/// j+1..=e, then the rows R of column e, the same for every column): for k in R all of s..=e,
/// with `rho` the index of k in R; for k inside the supernode (`inside`), s..k.
#[derive(Clone, Copy, Debug)]
struct Run {
    s: usize,
    e: usize,
    rho: usize,
    inside: bool,
}

impl Ldl {
    /// Analyse the symmetric matrix given by its upper-triangle CSC pattern (every diagonal
    /// entry present, rows sorted within each column).
    pub fn new(n: usize, colptr: &[usize], rowval: &[usize]) -> Result<Self, String> {
        Self::with_wide(n, colptr, rowval, WIDE_SUPERNODE)
    }

    /// As [`Ldl::new`], with supernodes of at least `wide` columns treated as dense runs
    /// (`usize::MAX`: none, every update entry by entry).
    pub fn with_wide(n: usize, colptr: &[usize], rowval: &[usize], wide: usize) -> Result<Self, String> {
        let symb = SymbolicSparseColMatRef::new_checked(n, n, colptr, None, rowval);
        // The AMD ordering alone (faer's symbolic Cholesky would compute it the same way and
        // then a symbolic factorisation this analysis does itself below).
        let (mut perm, mut perm_inv) = (vec![0usize; n], vec![0usize; n]);
        let mut mem = MemBuffer::try_new(amd::order_maybe_unsorted_scratch::<usize>(n, rowval.len()))
            .map_err(|_| "KKT ordering: out of memory".to_string())?;
        amd::order_maybe_unsorted(&mut perm, &mut perm_inv, symb, amd::Control::default(), MemStack::new(&mut mem))
            .map_err(|e| format!("KKT ordering: {e:?}"))?;
        let mut inv = vec![0; n];
        for (new, &old) in perm.iter().enumerate() {
            inv[old] = new;
        }
        // The permuted upper triangle: entry (r, c) of the original goes to (inv r, inv c),
        // swapped into the upper triangle.
        let mut entries: Vec<(usize, usize)> = Vec::with_capacity(rowval.len());
        for c in 0..n {
            for &r in &rowval[colptr[c]..colptr[c + 1]] {
                let (a, b) = (inv[r], inv[c]);
                entries.push((a.min(b), a.max(b)));
            }
        }
        let (cp, ci, scatter) = super::csc_of_coords(&entries, n, n);
        // Elimination tree and the row patterns of L (Davis's ldl_symbolic, with each row's
        // reach kept and sorted).
        let mut parent = vec![usize::MAX; n];
        let mut flag = vec![usize::MAX; n];
        let mut lnz = vec![0usize; n];
        let (mut rp, mut rows) = (vec![0; n + 1], Vec::new());
        for k in 0..n {
            flag[k] = k;
            let start = rows.len();
            for p in cp[k]..cp[k + 1] {
                let mut i = ci[p];
                if i >= k {
                    continue;
                }
                while flag[i] != k {
                    if parent[i] == usize::MAX {
                        parent[i] = k;
                    }
                    rows.push(i);
                    flag[i] = k;
                    i = parent[i];
                }
            }
            // Increasing column order: a topological order of the elimination tree (a
            // column's parent is a later column).
            rows[start..].sort_unstable();
            for &j in &rows[start..] {
                lnz[j] += 1;
            }
            rp[k + 1] = rows.len();
        }
        let mut lp = vec![0; n + 1];
        for j in 0..n {
            lp[j + 1] = lp[j] + lnz[j];
        }
        let mut fill = lp[..n].to_vec();
        let mut li = vec![0; lp[n]];
        let mut lpos = vec![0; rows.len()];
        for k in 0..n {
            for q in rp[k]..rp[k + 1] {
                let j = rows[q];
                lpos[q] = fill[j];
                li[fill[j]] = k;
                fill[j] += 1;
            }
        }
        // Fundamental supernodes (j+1 is the parent of j and column j's rows are j+1 and those
        // of column j+1): the wide ones are dense lower triangles over contiguous columns, so
        // a row's updates through them run over contiguous rows of y and of each column of L
        // (vectorisable, no index loads) instead of entry by entry.
        let cc = |j: usize| lp[j + 1] - lp[j];
        let mut sup: Vec<(usize, usize)> = Vec::new();
        let mut sup_of = vec![usize::MAX; n];
        let mut j = 0;
        while j < n {
            let s0 = j;
            while j + 1 < n && cc(j) > 0 && li[lp[j]] == j + 1 && cc(j) == cc(j + 1) + 1 {
                j += 1;
            }
            if j + 1 - s0 >= wide {
                for c in s0..=j {
                    sup_of[c] = sup.len();
                }
                sup.push((s0, j));
            }
            j += 1;
        }
        let (mut op_ptr, mut ops, mut runs) = (vec![0; n + 1], Vec::new(), Vec::new());
        let mut ent: Vec<(usize, usize)> = Vec::new();
        let mut t_len = 0;
        for k in 0..n {
            ent.clear();
            ent.extend((rp[k]..rp[k + 1]).map(|q| (rows[q], lpos[q])));
            let mut q = 0;
            while q < ent.len() {
                let (j, pos) = ent[q];
                let si = sup_of[j];
                if si != usize::MAX && j == sup[si].0 {
                    let (s0, e) = sup[si];
                    let inside = k <= e;
                    let count = if inside { k - s0 } else { e + 1 - s0 };
                    let contiguous = q + count <= ent.len() && (0..count).all(|c| ent[q + c].0 == s0 + c);
                    if contiguous {
                        let rho = if inside { 0 } else { ent[q + count - 1].1 - lp[e] };
                        t_len = t_len.max(rho);
                        ops.push((RUN | runs.len() as u32, 0));
                        runs.push(Run { s: s0, e, rho, inside });
                        q += count;
                        continue;
                    }
                }
                ops.push((j as u32, pos as u32));
                q += 1;
            }
            op_ptr[k + 1] = ops.len();
        }
        if lp[n] >= RUN as usize || n >= RUN as usize {
            return Err("KKT too large for 31-bit indices".into());
        }
        let nnz_l = lp[n];
        let contig = (0..n).map(|j| (0..cc(j)).take_while(|&t| li[lp[j] + t] == j + 1 + t).count() as u32).collect();
        Ok(Self {
            contig,
            op_ptr,
            ops,
            runs,
            t: vec![0.0; t_len],
            n,
            perm,
            cx: vec![0.0; ci.len()],
            cp,
            ci,
            scatter,
            rp,
            rows,
            lpos,
            lp,
            li: li.iter().map(|&i| i as u32).collect(),
            lx: vec![0.0; nnz_l],
            d: vec![0.0; n],
            dinv: vec![0.0; n],
            y: vec![0.0; n],
        })
    }

    /// Nonzeros of the strict lower triangle of L.
    pub fn nnz_l(&self) -> usize {
        self.lp[self.n]
    }

    /// Multiply-adds of one numeric factorisation, and the largest column count of L.
    pub fn work(&self) -> (usize, usize) {
        let mut w = 0;
        for k in 0..self.n {
            for q in self.rp[k]..self.rp[k + 1] {
                w += self.lpos[q] - self.lp[self.rows[q]];
            }
        }
        let max_col = (0..self.n).map(|j| self.lp[j + 1] - self.lp[j]).max().unwrap_or(0);
        (w, max_col)
    }

    /// Factorise the matrix with the analysed pattern and these upper-triangle values (in the
    /// caller's CSC order). `None` if a pivot is not finite; zero pivots count in the inertia.
    pub fn factor(&mut self, values: &[f64]) -> Option<Inertia> {
        self.cx.fill(0.0);
        for (p, &q) in self.scatter.iter().enumerate() {
            self.cx[q] += values[p];
        }
        let (y, lx, li, d, dinv) =
            (&mut self.y[..], &mut self.lx[..], &self.li[..], &mut self.d[..], &mut self.dinv[..]);
        let mut inertia = Inertia { pos: 0, neg: 0, zero: 0 };
        for k in 0..self.n {
            // y = column k of the upper triangle (rows <= k).
            let (a, b) = (self.cp[k], self.cp[k + 1]);
            for (&i, &v) in self.ci[a..b].iter().zip(&self.cx[a..b]) {
                y[i] += v;
            }
            let mut dk = y[k];
            y[k] = 0.0;
            for &(a, b) in &self.ops[self.op_ptr[k]..self.op_ptr[k + 1]] {
                if a & RUN == 0 {
                    let (j, end) = (a as usize, b as usize);
                    let yj = y[j];
                    y[j] = 0.0;
                    let start = self.lp[j];
                    for (&i, &l) in li[start..end].iter().zip(&lx[start..end]) {
                        // SAFETY: every row index of L is below n = y.len() (symbolic phase).
                        unsafe { *y.get_unchecked_mut(i as usize) -= l * yj };
                    }
                    let l = yj * dinv[j];
                    dk -= l * yj;
                    lx[end] = l;
                    continue;
                }
                // A run over the supernode s..=e: the same updates, column by column, over
                // the contiguous rows j+1.. of the supernode, and (row k below it) over the
                // first rho rows of R, accumulated in t and scattered once.
                let Run { s, e, rho, inside } = self.runs[(a & !RUN) as usize];
                let last = if inside { k } else { e + 1 };
                let t = &mut self.t[..rho];
                t.fill(0.0);
                let lp = &self.lp[..];
                // Columns in blocks of four: the block's own rows first, one column after the
                // other, then the rows past the block and the rows of R once with all four
                // columns (each entry still receives its updates in column order, so the
                // result is the column-by-column one; a quarter of the loads and stores of y).
                let mut j0 = s;
                while j0 + 4 <= last {
                    let mut z = [0.0; 4];
                    for b in 0..4 {
                        let j = j0 + b;
                        let yj = y[j];
                        y[j] = 0.0;
                        let col = lp[j];
                        for q in j + 1..j0 + 4 {
                            y[q] -= lx[col + q - j - 1] * yj;
                        }
                        z[b] = yj;
                        let l = yj * dinv[j];
                        dk -= l * yj;
                        lx[if inside { col + k - 1 - j } else { col + e - j + rho }] = l;
                    }
                    let jb = j0 + 4;
                    let len = last - jb;
                    let c: [usize; 4] = std::array::from_fn(|b| lp[j0 + b] + jb - (j0 + b) - 1);
                    let (c0, c1, c2, c3) =
                        (&lx[c[0]..c[0] + len], &lx[c[1]..c[1] + len], &lx[c[2]..c[2] + len], &lx[c[3]..c[3] + len]);
                    let yb = &mut y[jb..last];
                    for q in 0..len {
                        yb[q] = (((yb[q] - c0[q] * z[0]) - c1[q] * z[1]) - c2[q] * z[2]) - c3[q] * z[3];
                    }
                    if !inside {
                        let r: [usize; 4] = std::array::from_fn(|b| lp[j0 + b] + e - (j0 + b));
                        let (r0, r1, r2, r3) = (
                            &lx[r[0]..r[0] + rho],
                            &lx[r[1]..r[1] + rho],
                            &lx[r[2]..r[2] + rho],
                            &lx[r[3]..r[3] + rho],
                        );
                        for q in 0..rho {
                            t[q] = (((t[q] - r0[q] * z[0]) - r1[q] * z[1]) - r2[q] * z[2]) - r3[q] * z[3];
                        }
                    }
                    j0 = jb;
                }
                for j in j0..last {
                    let (lo, hi) = y.split_at_mut(j + 1);
                    let yj = lo[j];
                    lo[j] = 0.0;
                    let col = self.lp[j];
                    let w = last - 1 - j;
                    for (v, &l) in hi[..w].iter_mut().zip(&lx[col..col + w]) {
                        *v -= l * yj;
                    }
                    let r = col + e - j;
                    if !inside {
                        for (v, &l) in t.iter_mut().zip(&lx[r..r + rho]) {
                            *v -= l * yj;
                        }
                    }
                    let l = yj * dinv[j];
                    dk -= l * yj;
                    lx[if inside { col + w } else { r + rho }] = l;
                }
                let re = self.lp[e];
                for (&i, &v) in li[re..re + rho].iter().zip(t.iter()) {
                    y[i as usize] += v;
                }
            }
            record_pivot(&mut inertia, dk)?;
            d[k] = dk;
            dinv[k] = 1.0 / dk;
        }
        Some(inertia)
    }

    /// The plain up-looking factorisation (every update entry by entry, the row patterns in
    /// increasing column order, division by the pivots): the reference the tests compare
    /// [`Ldl::factor`] with, also in speed.
    #[cfg(test)]
    pub fn factor_reference(&mut self, values: &[f64]) -> Option<Inertia> {
        self.cx.fill(0.0);
        for (p, &q) in self.scatter.iter().enumerate() {
            self.cx[q] += values[p];
        }
        let (y, lx, li, d) = (&mut self.y[..], &mut self.lx[..], &self.li[..], &mut self.d[..]);
        let mut inertia = Inertia { pos: 0, neg: 0, zero: 0 };
        for k in 0..self.n {
            let (a, b) = (self.cp[k], self.cp[k + 1]);
            for (&i, &v) in self.ci[a..b].iter().zip(&self.cx[a..b]) {
                y[i] += v;
            }
            let mut dk = y[k];
            y[k] = 0.0;
            let (a, b) = (self.rp[k], self.rp[k + 1]);
            for (&j, &end) in self.rows[a..b].iter().zip(&self.lpos[a..b]) {
                let yj = y[j];
                y[j] = 0.0;
                let start = self.lp[j];
                for (&i, &l) in li[start..end].iter().zip(&lx[start..end]) {
                    y[i as usize] -= l * yj;
                }
                let l = yj / d[j];
                dk -= l * yj;
                lx[end] = l;
            }
            record_pivot(&mut inertia, dk)?;
            d[k] = dk;
            self.dinv[k] = 1.0 / dk;
        }
        Some(inertia)
    }

    /// Solve with the last factorisation, in place (`rhs` in the caller's ordering). A
    /// column's leading run of contiguous rows (most of a supernode's column) is done without
    /// index loads; every entry of y receives the same operations in the same order as entry
    /// by entry.
    pub fn solve(&mut self, rhs: &mut [f64]) {
        let n = self.n;
        let y = &mut self.y;
        for k in 0..n {
            y[k] = rhs[self.perm[k]];
        }
        for j in 0..n {
            let yj = y[j];
            if yj != 0.0 {
                let (a, b) = (self.lp[j], self.lp[j + 1]);
                let c = self.contig[j] as usize;
                for (v, &l) in y[j + 1..j + 1 + c].iter_mut().zip(&self.lx[a..a + c]) {
                    *v -= l * yj;
                }
                for (&i, &l) in self.li[a + c..b].iter().zip(&self.lx[a + c..b]) {
                    // SAFETY: every row index of L is below n = y.len() (symbolic phase).
                    unsafe { *y.get_unchecked_mut(i as usize) -= l * yj };
                }
            }
        }
        for (v, &dk) in y.iter_mut().zip(&self.dinv) {
            *v *= dk;
        }
        // Back substitution: each column's dot product in four partial sums (entry q of every
        // group of four into sum q, the rest into sum 0), so the additions do not wait on one
        // another (a single running sum is a chain of dependent adds).
        for j in (0..n).rev() {
            let (a, b) = (self.lp[j], self.lp[j + 1]);
            let groups = (b - a) / 4;
            let dense = groups.min(self.contig[j] as usize / 4);
            let mut acc = [0.0f64; 4];
            let (ld, yd) = (&self.lx[a..a + 4 * dense], &y[j + 1..j + 1 + 4 * dense]);
            for (lc, yc) in ld.chunks_exact(4).zip(yd.chunks_exact(4)) {
                for q in 0..4 {
                    acc[q] += lc[q] * yc[q];
                }
            }
            let (gi, gx) = (&self.li[a + 4 * dense..a + 4 * groups], &self.lx[a + 4 * dense..a + 4 * groups]);
            for (ic, lc) in gi.chunks_exact(4).zip(gx.chunks_exact(4)) {
                for q in 0..4 {
                    // SAFETY: as above.
                    acc[q] += lc[q] * unsafe { *y.get_unchecked(ic[q] as usize) };
                }
            }
            for (&i, &l) in self.li[a + 4 * groups..b].iter().zip(&self.lx[a + 4 * groups..b]) {
                // SAFETY: as above.
                acc[0] += l * unsafe { *y.get_unchecked(i as usize) };
            }
            y[j] -= (acc[0] + acc[1]) + (acc[2] + acc[3]);
        }
        for k in 0..n {
            rhs[self.perm[k]] = y[k];
        }
        y.fill(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The upper triangle of a dense symmetric matrix in CSC (every diagonal entry kept).
    fn upper_csc(dense: &[Vec<f64>]) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        let (mut colptr, mut rowval, mut vals) = (vec![0], vec![], vec![]);
        for c in 0..dense.len() {
            for r in 0..=c {
                if dense[r][c] != 0.0 || r == c {
                    rowval.push(r);
                    vals.push(dense[r][c]);
                }
            }
            colptr.push(rowval.len());
        }
        (colptr, rowval, vals)
    }

    /// A small indefinite KKT-like matrix: factor, check the inertia, solve, check the residual.
    #[test]
    fn factors_and_solves_an_indefinite_kkt_matrix() {
        // [ H  J^T ; J  -D_c ] with H = tridiagonal SPD (4x4), J = 2x4.
        let n = 6;
        let mut dense = vec![vec![0.0; n]; n];
        for i in 0..4 {
            dense[i][i] = 4.0 + i as f64;
            if i + 1 < 4 {
                dense[i][i + 1] = -1.0;
                dense[i + 1][i] = -1.0;
            }
        }
        let j = [[1.0, 0.0, 2.0, 0.0], [0.0, 1.0, 0.0, -1.0]];
        for r in 0..2 {
            for c in 0..4 {
                dense[4 + r][c] = j[r][c];
                dense[c][4 + r] = j[r][c];
            }
            dense[4 + r][4 + r] = [-0.5, -1e-3][r]; // an inequality's barrier term, a small delta_c
        }
        let (colptr, rowval, vals) = upper_csc(&dense);
        let mut ldl = Ldl::new(n, &colptr, &rowval).expect("analysis");
        let inertia = ldl.factor(&vals).expect("factor");
        assert_eq!(inertia, Inertia { pos: 4, neg: 2, zero: 0 });
        let b: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let mut x = b.clone();
        ldl.solve(&mut x);
        for r in 0..n {
            let ax: f64 = (0..n).map(|c| dense[r][c] * x[c]).sum();
            assert!((ax - b[r]).abs() < 1e-9 * (1.0 + b[r].abs()), "row {r}: {ax} vs {}", b[r]);
        }
        // Refactorise with other values on the same pattern (the solver's use).
        let vals2: Vec<f64> = vals.iter().map(|v| v * 2.0).collect();
        assert_eq!(ldl.factor(&vals2), Some(inertia));
        let mut x2 = b.clone();
        ldl.solve(&mut x2);
        for r in 0..n {
            assert!((x2[r] - 0.5 * x[r]).abs() < 1e-9 * (1.0 + x[r].abs()));
        }
    }

    /// Random sparse quasi-definite matrices [H J^T; J -D] (H positive definite, D > 0, so
    /// every symmetric ordering factorises without pivoting): the inertia is exactly (nh, m)
    /// and the solve matches the residual of a dense check, on refactorisation too.
    #[test]
    fn random_quasi_definite_matrices_solve_to_round_off() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(849);
        let mut rnd = move || -> f64 { rng.random_range(0.0..1.0) };
        let mut runs = 0;
        for &(nh, m) in &[(30usize, 12usize), (80, 40), (150, 90)] {
            let n = nh + m;
            for round in 0..2 {
                let mut dense = vec![vec![0.0; n]; n];
                for i in 0..nh {
                    dense[i][i] = 1.0 + 4.0 * rnd();
                    for j in 0..i {
                        if rnd() < 0.05 {
                            let v = rnd() - 0.5;
                            dense[i][j] = v;
                            dense[j][i] = v;
                            dense[i][i] += v.abs();
                            dense[j][j] += v.abs();
                        }
                    }
                }
                for r in 0..m {
                    let i = nh + r;
                    dense[i][i] = -(1e-3 + rnd());
                    for j in 0..nh {
                        if rnd() < 0.08 || j == r % nh {
                            let v = 2.0 * rnd() - 1.0;
                            dense[i][j] = v;
                            dense[j][i] = v;
                        }
                    }
                }
                let (colptr, rowval, vals) = upper_csc(&dense);
                // Entry by entry, and with every supernode of 2 or more columns as a dense run.
                for wide in [usize::MAX, 2] {
                    let mut ldl = Ldl::with_wide(n, &colptr, &rowval, wide).expect("analysis");
                    runs += ldl.runs.len();
                    for scale in [1.0, 3.0] {
                        let v: Vec<f64> = vals.iter().map(|x| x * scale).collect();
                        let inertia = ldl.factor(&v).expect("factor");
                        assert_eq!(inertia, Inertia { pos: nh, neg: m, zero: 0 }, "n = {n}, round {round}");
                        let b: Vec<f64> = (0..n).map(|_| rnd() - 0.5).collect();
                        let mut x = b.clone();
                        ldl.solve(&mut x);
                        let res = (0..n)
                            .map(|r| ((0..n).map(|c| scale * dense[r][c] * x[c]).sum::<f64>() - b[r]).abs())
                            .fold(0.0, f64::max);
                        assert!(res < 1e-10, "n = {n}, wide {wide}: residual {res:e}");
                        // The same factors as the plain up-looking algorithm, to round-off.
                        let (lx, d) = (ldl.lx.clone(), ldl.d.clone());
                        assert_eq!(ldl.factor_reference(&v), Some(inertia));
                        let dl = lx
                            .iter()
                            .zip(&ldl.lx)
                            .chain(d.iter().zip(&ldl.d))
                            .map(|(a, b)| (a - b).abs() / (1.0 + b.abs()))
                            .fold(0.0, f64::max);
                        assert!(dl < 1e-12, "n = {n}, wide {wide}: factors differ by {dl:e}");
                    }
                }
            }
        }
        assert!(runs > 0, "no supernode run was exercised");
    }
}
