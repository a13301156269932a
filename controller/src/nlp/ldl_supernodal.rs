//! Supernodal sparse LDL^T without pivoting, for the interior point's KKT matrix.
//!
//! The same ordering and the same L as [`super::ldl`] (whose symbolic analysis it starts
//! from), stored and computed by supernodes: sets of consecutive columns that share one row
//! pattern below their diagonal block, each kept as a dense column-major block (the left-looking
//! supernodal scheme of CHOLMOD: Y. Chen, T. A. Davis, W. W. Hager, S. Rajamanickam, "Algorithm
//! 887: CHOLMOD, supernodal sparse Cholesky factorization and update/downdate", ACM TOMS 35(3),
//! 2008). The supernodes are relaxed as CHOLMOD relaxes them: a chain of columns in which each
//! column's parent in the elimination tree is the next one is merged into one supernode when
//! the explicit zeros this adds stay below a fraction of its entries (any at 4 columns or
//! fewer, 80 % up to 16, 10 % up to 48, 5 % above). The LGR collocation gives the KKT matrix
//! dense phase blocks, so most of the work then runs as dense loops over contiguous memory:
//!
//! - the update of a supernode by a descendant is one dense product L_d D_d L_d^T of the
//!   descendant's rows that meet the supernode, scattered once through precomputed relative
//!   row indices;
//! - the diagonal block is factorised in place, dense, column by column;
//! - the triangular solves run per supernode over a contiguous copy of its rows.
//!
//! Everything that depends only on the pattern (supernodes, their rows, the update lists and
//! relative indices, where each of the caller's values goes) is done once per pattern.

use super::ldl::{record_pivot, Inertia, Ldl};

/// An update of supernode `s` (the list it is in) by the descendant `src`: the rows
/// `p1..p2` of `src`'s row list lie in the columns of `s`, the rows `p1..` below them in `s`'s
/// rows; `rel` is the offset in [`SupernodalLdl::rel`] of their local rows in `s`.
#[derive(Clone, Copy, Debug)]
struct Update {
    src: u32,
    p1: u32,
    p2: u32,
    rel: u32,
}

#[derive(Clone)]
pub(crate) struct SupernodalLdl {
    /// perm[new] = old.
    perm: Vec<usize>,
    /// Offset in `lx` of each of the caller's upper-triangle values (their mirror in L).
    amap: Vec<usize>,
    /// Supernode s: columns `first[s]..first[s + 1]`; rows `rows[rptr[s]..rptr[s + 1]]`
    /// (its own columns first, then the rows below, increasing); block `lx[vptr[s]..]`,
    /// column-major, rows x columns, the unit diagonal and the upper part unused.
    first: Vec<usize>,
    rptr: Vec<usize>,
    rows: Vec<u32>,
    vptr: Vec<usize>,
    lx: Vec<f64>,
    /// The updates into supernode s: `upd[uptr[s]..uptr[s + 1]]`.
    uptr: Vec<usize>,
    upd: Vec<Update>,
    rel: Vec<u32>,
    d: Vec<f64>,
    dinv: Vec<f64>,
    /// Scratch: an update's dense product; a supernode's rows in the solves.
    work: Vec<f64>,
    z: Vec<f64>,
    y: Vec<f64>,
}

/// dst += sign * (l[0] cf[0] + l[1] cf[1] + l[2] cf[2] + l[3] cf[3]) over dst's length (each
/// l at least as long): one load and store of dst for four multiply-adds.
#[inline(always)]
fn axpy4(dst: &mut [f64], l: [&[f64]; 4], cf: [f64; 4], sign: f64) {
    let len = dst.len();
    let (l0, l1, l2, l3) = (&l[0][..len], &l[1][..len], &l[2][..len], &l[3][..len]);
    let c = cf.map(|v| v * sign);
    for q in 0..len {
        dst[q] += ((l0[q] * c[0] + l1[q] * c[1]) + l2[q] * c[2]) + l3[q] * c[3];
    }
}

/// Sources narrower than this update their targets entry by entry, without the dense product.
const NARROW: usize = 4;

/// CHOLMOD's supernode relaxation (its `nrelax` and `zrelax` defaults): may a supernode of
/// `ncols` columns carry `zeros` explicit zeros among `total` entries?
fn relax_ok(ncols: usize, zeros: usize, total: usize) -> bool {
    let z = zeros as f64 / total.max(1) as f64;
    zeros == 0 || ncols <= 4 || (ncols <= 16 && z < 0.8) || (ncols <= 48 && z < 0.1) || z < 0.05
}

/// A postorder of the elimination tree given by L's column patterns (`lp`, `li`, rows
/// increasing, so a column's parent is its first row): post[new] = old, the children of every
/// column in increasing order of their row counts.
fn postorder(n: usize, lp: &[usize], li: &[u32]) -> Vec<usize> {
    let cnt = |j: usize| lp[j + 1] - lp[j];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut roots = Vec::new();
    for j in 0..n {
        if cnt(j) > 0 {
            children[li[lp[j]] as usize].push(j);
        } else {
            roots.push(j);
        }
    }
    for c in &mut children {
        c.sort_by_key(|&j| (cnt(j), j));
    }
    let mut post = Vec::with_capacity(n);
    let mut stack: Vec<(usize, usize)> = Vec::new();
    for &r in &roots {
        stack.push((r, 0));
        while let Some(&mut (j, ref mut next)) = stack.last_mut() {
            if *next < children[j].len() {
                let c = children[j][*next];
                *next += 1;
                stack.push((c, 0));
            } else {
                post.push(j);
                stack.pop();
            }
        }
    }
    post
}

impl SupernodalLdl {
    /// Analyse the symmetric matrix given by its upper-triangle CSC pattern (every diagonal
    /// entry present, rows sorted within each column).
    pub fn new(n: usize, colptr: &[usize], rowval: &[usize]) -> Result<Self, String> {
        // AMD, then a postorder of its elimination tree (the same fill) in which each column's
        // last child, the one visited just before it, is the child with the most rows: the
        // chains of a supernode then come out as consecutive columns (as in CHOLMOD).
        let amd_order = super::ldl::amd(n, colptr, rowval)?;
        let first_pass = Ldl::with_ordering(n, colptr, rowval, amd_order.clone(), usize::MAX)?;
        let post = {
            let pat = first_pass.pattern();
            postorder(n, pat.lp, pat.li)
        };
        let base = Ldl::with_ordering(n, colptr, rowval, post.iter().map(|&k| amd_order[k]).collect(), usize::MAX)?;
        let pat = base.pattern();
        let (lp, li) = (pat.lp, pat.li);
        let cnt = |j: usize| lp[j + 1] - lp[j];
        let parent = |j: usize| if cnt(j) > 0 { li[lp[j]] as usize } else { usize::MAX };
        // Relaxed supernodes along chains j -> j + 1 of the elimination tree: column c of a
        // supernode c0..=c1 then has the rows c+1..=c1 and those of column c1 below it
        // (pattern(c) lies within them, as pattern(j) \ {parent} lies in pattern(parent)).
        let mut first = vec![0usize];
        let mut c0 = 0;
        for j in 0..n {
            let extend = j + 1 < n && parent(j) == j + 1 && {
                let c1 = j + 1;
                let (mut zeros, mut total) = (0, 0);
                for c in c0..=c1 {
                    let padded = (c1 - c) + cnt(c1);
                    zeros += padded - cnt(c);
                    total += padded + 1;
                }
                relax_ok(c1 + 1 - c0, zeros, total)
            };
            if !extend {
                first.push(j + 1);
                c0 = j + 1;
            }
        }
        let ns = first.len() - 1;
        let mut sn_of = vec![0usize; n];
        let (mut rptr, mut rows, mut vptr) = (vec![0usize], Vec::new(), vec![0usize]);
        for s in 0..ns {
            let (a, b) = (first[s], first[s + 1]);
            for c in a..b {
                sn_of[c] = s;
                rows.push(c as u32);
            }
            rows.extend_from_slice(&li[lp[b - 1]..lp[b]]);
            rptr.push(rows.len());
            vptr.push(vptr[s] + (rptr[s + 1] - rptr[s]) * (b - a));
        }
        let local_row = |s: usize, r: usize| -> usize {
            let (a, b) = (first[s], first[s + 1]);
            if r < b {
                r - a
            } else {
                let below = &rows[rptr[s] + (b - a)..rptr[s + 1]];
                (b - a) + below.binary_search(&(r as u32)).expect("row in the supernode's pattern")
            }
        };
        // The caller's value p sits at (r, c), r <= c, of the permuted upper triangle: L's entry
        // (c, r), in the supernode of column r.
        let mut col_of = vec![0usize; pat.ci.len()];
        for c in 0..n {
            col_of[pat.cp[c]..pat.cp[c + 1]].fill(c);
        }
        let amap = pat
            .scatter
            .iter()
            .map(|&q| {
                let (r, c) = (pat.ci[q], col_of[q]);
                let s = sn_of[r];
                let nr = rptr[s + 1] - rptr[s];
                vptr[s] + (r - first[s]) * nr + local_row(s, c)
            })
            .collect();
        // Updates: the rows below each supernode, grouped by the supernode whose columns they
        // fall in.
        let mut by_target: Vec<Vec<Update>> = vec![Vec::new(); ns];
        let mut rel = Vec::new();
        let mut work_len = 0;
        for src in 0..ns {
            let r = &rows[rptr[src]..rptr[src + 1]];
            let nr = r.len();
            let mut i = first[src + 1] - first[src];
            while i < nr {
                let s = sn_of[r[i] as usize];
                let p1 = i;
                while i < nr && (r[i] as usize) < first[s + 1] {
                    i += 1;
                }
                let off = rel.len();
                rel.extend(r[p1..].iter().map(|&row| local_row(s, row as usize) as u32));
                work_len = work_len.max((nr - p1) * (i - p1));
                by_target[s].push(Update { src: src as u32, p1: p1 as u32, p2: i as u32, rel: off as u32 });
            }
        }
        let mut uptr = vec![0usize];
        let mut upd = Vec::new();
        for list in by_target {
            upd.extend(list);
            uptr.push(upd.len());
        }
        if rel.len() >= u32::MAX as usize || rows.len() >= u32::MAX as usize {
            return Err("KKT too large for 32-bit indices".into());
        }
        if std::env::var_os("AGV_SN_INFO").is_some() {
            let mut hist = std::collections::BTreeMap::new();
            for s in 0..ns {
                let (nc, nr) = (first[s + 1] - first[s], rptr[s + 1] - rptr[s]);
                let e = hist.entry(nc.min(64).next_power_of_two()).or_insert((0usize, 0usize, 0usize));
                e.0 += 1;
                e.1 += nr - nc;
                e.2 += (0..nc).map(|j| (nr - j - 1) * (nr - j - 1)).sum::<usize>() / 2;
            }
            let lower: usize = (0..ns).map(|s| (0..first[s + 1] - first[s]).map(|j| rptr[s + 1] - rptr[s] - j - 1).sum::<usize>()).sum();
            eprintln!("supernodes by width (up to): count, rows below, ~multiply-adds: {hist:?}; updates {}; stored strict lower entries {lower} (nnz(L) {})", upd.len(), lp[n]);
        }
        let max_rows = (0..ns).map(|s| rptr[s + 1] - rptr[s]).max().unwrap_or(0);
        let nx = vptr[ns];
        Ok(Self {
            perm: pat.perm.to_vec(),
            amap,
            first,
            rptr,
            rows,
            vptr,
            lx: vec![0.0; nx],
            uptr,
            upd,
            rel,
            d: vec![0.0; n],
            dinv: vec![0.0; n],
            work: vec![0.0; work_len],
            z: vec![0.0; max_rows],
            y: vec![0.0; n],
        })
    }

    /// Number of supernodes and of stored entries of L (explicit zeros and the diagonal blocks'
    /// unused upper parts included).
    pub fn stored(&self) -> (usize, usize) {
        (self.first.len() - 1, self.lx.len())
    }

    /// Factorise the matrix with the analysed pattern and these upper-triangle values (in the
    /// caller's CSC order). `None` if a pivot is not finite; zero pivots count in the inertia.
    pub fn factor(&mut self, values: &[f64]) -> Option<Inertia> {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.factor_avx2(values) };
        }
        self.factor_impl(values)
    }

    /// [`Self::factor`] compiled for AVX2: the same operations in the same order (no fused
    /// multiply-adds), so the same bits, on wider vectors.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn factor_avx2(&mut self, values: &[f64]) -> Option<Inertia> {
        self.factor_impl(values)
    }

    #[inline(always)]
    fn factor_impl(&mut self, values: &[f64]) -> Option<Inertia> {
        let lx = &mut self.lx[..];
        lx.fill(0.0);
        for (&o, &v) in self.amap.iter().zip(values) {
            lx[o] += v;
        }
        let mut inertia = Inertia { pos: 0, neg: 0, zero: 0 };
        let ns = self.first.len() - 1;
        for s in 0..ns {
            let (f, nc) = (self.first[s], self.first[s + 1] - self.first[s]);
            let nr = self.rptr[s + 1] - self.rptr[s];
            let vb = self.vptr[s];
            for u in &self.upd[self.uptr[s]..self.uptr[s + 1]] {
                let src = u.src as usize;
                let (fd, ncd) = (self.first[src], self.first[src + 1] - self.first[src]);
                let nrd = self.rptr[src + 1] - self.rptr[src];
                let (p1, p2) = (u.p1 as usize, u.p2 as usize);
                let (m, k) = (nrd - p1, p2 - p1);
                let rel = &self.rel[u.rel as usize..u.rel as usize + m];
                if ncd < NARROW {
                    // A narrow source: its columns straight into the target's entries.
                    let (srcx, blk) = lx.split_at_mut(vb);
                    let blk = &mut blk[..nr * nc];
                    for t in 0..ncd {
                        let col = &srcx[self.vptr[src] + t * nrd + p1..self.vptr[src] + (t + 1) * nrd];
                        let dt = self.d[fd + t];
                        for kk in 0..k {
                            let coeff = col[kk] * dt;
                            if coeff != 0.0 {
                                let tcol = &mut blk[rel[kk] as usize * nr..(rel[kk] as usize + 1) * nr];
                                for (&ri, &l) in rel[kk..].iter().zip(&col[kk..]) {
                                    // SAFETY: every relative row is below nr (symbolic phase).
                                    unsafe { *tcol.get_unchecked_mut(ri as usize) -= l * coeff };
                                }
                            }
                        }
                    }
                    continue;
                }
                // C = L_d[p1.., :] D_d L_d[p1..p2, :]^T (lower part), column by column, four
                // source columns at a time.
                let c = &mut self.work[..m * k];
                let (srcx, _) = lx.split_at(vb);
                let sx = &srcx[self.vptr[src]..self.vptr[src] + nrd * ncd];
                let ds = &self.d[fd..fd + ncd];
                for kk in 0..k {
                    let ccol = &mut c[kk * m + kk..(kk + 1) * m];
                    ccol.fill(0.0);
                    let r0 = p1 + kk;
                    let mut t = 0;
                    while t + 4 <= ncd {
                        let cf: [f64; 4] = std::array::from_fn(|b| sx[(t + b) * nrd + r0] * ds[t + b]);
                        let l: [&[f64]; 4] = std::array::from_fn(|b| &sx[(t + b) * nrd + r0..(t + b + 1) * nrd]);
                        axpy4(ccol, l, cf, 1.0);
                        t += 4;
                    }
                    while t < ncd {
                        let cf = sx[t * nrd + r0] * ds[t];
                        for (ci, &lv) in ccol.iter_mut().zip(&sx[t * nrd + r0..(t + 1) * nrd]) {
                            *ci += lv * cf;
                        }
                        t += 1;
                    }
                }
                let blk = &mut lx[vb..vb + nr * nc];
                for kk in 0..k {
                    let tcol = &mut blk[rel[kk] as usize * nr..(rel[kk] as usize + 1) * nr];
                    for (&ri, &ci) in rel[kk..].iter().zip(&c[kk * m + kk..(kk + 1) * m]) {
                        // SAFETY: every relative row is below nr (symbolic phase).
                        unsafe { *tcol.get_unchecked_mut(ri as usize) -= ci };
                    }
                }
            }
            // The dense diagonal block and the rows below it, column by column (left-looking
            // within the supernode, four earlier columns at a time).
            let blk = &mut lx[vb..vb + nr * nc];
            for k in 0..nc {
                let (before, rest) = blk.split_at_mut(k * nr);
                let colk = &mut rest[k..nr];
                let mut j = 0;
                while j + 4 <= k {
                    let cf: [f64; 4] = std::array::from_fn(|b| before[(j + b) * nr + k] * self.d[f + j + b]);
                    let l: [&[f64]; 4] = std::array::from_fn(|b| &before[(j + b) * nr + k..(j + b + 1) * nr]);
                    axpy4(colk, l, cf, -1.0);
                    j += 4;
                }
                while j < k {
                    let cf = before[j * nr + k] * self.d[f + j];
                    for (a, &lv) in colk.iter_mut().zip(&before[j * nr + k..(j + 1) * nr]) {
                        *a -= lv * cf;
                    }
                    j += 1;
                }
                let dk = colk[0];
                record_pivot(&mut inertia, dk)?;
                let inv = 1.0 / dk;
                self.d[f + k] = dk;
                self.dinv[f + k] = inv;
                for v in &mut colk[1..] {
                    *v *= inv;
                }
            }
        }
        Some(inertia)
    }

    /// Solve with the last factorisation, in place (`rhs` in the caller's ordering).
    pub fn solve(&mut self, rhs: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.solve_avx2(rhs) };
        }
        self.solve_impl(rhs)
    }

    /// [`Self::solve`] compiled for AVX2, as [`Self::factor_avx2`].
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn solve_avx2(&mut self, rhs: &mut [f64]) {
        self.solve_impl(rhs)
    }

    #[inline(always)]
    fn solve_impl(&mut self, rhs: &mut [f64]) {
        let y = &mut self.y[..];
        for (k, v) in y.iter_mut().enumerate() {
            *v = rhs[self.perm[k]];
        }
        let ns = self.first.len() - 1;
        for s in 0..ns {
            let (f, nc) = (self.first[s], self.first[s + 1] - self.first[s]);
            let nr = self.rptr[s + 1] - self.rptr[s];
            let blk = &self.lx[self.vptr[s]..self.vptr[s] + nr * nc];
            let r = &self.rows[self.rptr[s]..self.rptr[s + 1]];
            if nc < NARROW {
                for j in 0..nc {
                    let yj = y[f + j];
                    if yj != 0.0 {
                        for (&i, &l) in r[j + 1..].iter().zip(&blk[j * nr + j + 1..(j + 1) * nr]) {
                            // SAFETY: every row index is below n = y.len() (symbolic phase).
                            unsafe { *y.get_unchecked_mut(i as usize) -= l * yj };
                        }
                    }
                }
                continue;
            }
            let z = &mut self.z[..nr];
            z[..nc].copy_from_slice(&y[f..f + nc]);
            z[nc..].fill(0.0);
            // Four columns at a time: their triangle, then the rows below it with all four.
            let mut j0 = 0;
            while j0 + 4 <= nc {
                for j in j0..j0 + 3 {
                    let zj = z[j];
                    for q in j + 1..j0 + 4 {
                        z[q] -= blk[j * nr + q] * zj;
                    }
                }
                let zb = [z[j0], z[j0 + 1], z[j0 + 2], z[j0 + 3]];
                let l: [&[f64]; 4] = std::array::from_fn(|b| &blk[(j0 + b) * nr + j0 + 4..(j0 + b + 1) * nr]);
                axpy4(&mut z[j0 + 4..], l, zb, -1.0);
                j0 += 4;
            }
            for j in j0..nc {
                let zj = z[j];
                for (zi, &l) in z[j + 1..].iter_mut().zip(&blk[j * nr + j + 1..(j + 1) * nr]) {
                    *zi -= l * zj;
                }
            }
            y[f..f + nc].copy_from_slice(&z[..nc]);
            for (&r, &v) in self.rows[self.rptr[s] + nc..self.rptr[s + 1]].iter().zip(&z[nc..]) {
                y[r as usize] += v;
            }
        }
        for (v, &di) in y.iter_mut().zip(&self.dinv) {
            *v *= di;
        }
        for s in (0..ns).rev() {
            let (f, nc) = (self.first[s], self.first[s + 1] - self.first[s]);
            let nr = self.rptr[s + 1] - self.rptr[s];
            let blk = &self.lx[self.vptr[s]..self.vptr[s] + nr * nc];
            if nc < NARROW {
                let r = &self.rows[self.rptr[s]..self.rptr[s + 1]];
                for j in (0..nc).rev() {
                    let mut acc = 0.0;
                    for (&i, &l) in r[j + 1..].iter().zip(&blk[j * nr + j + 1..(j + 1) * nr]) {
                        // SAFETY: as above.
                        acc += l * unsafe { *y.get_unchecked(i as usize) };
                    }
                    y[f + j] -= acc;
                }
                continue;
            }
            let z = &mut self.z[..nr];
            z[..nc].copy_from_slice(&y[f..f + nc]);
            for (zi, &r) in z[nc..].iter_mut().zip(&self.rows[self.rptr[s] + nc..self.rptr[s + 1]]) {
                *zi = y[r as usize];
            }
            // The last nc % 4 columns one by one, then four columns at a time: their dot
            // products with the rows below them together, then their triangle.
            let rem = nc % 4;
            for j in (nc - rem..nc).rev() {
                let acc: f64 = blk[j * nr + j + 1..(j + 1) * nr].iter().zip(&z[j + 1..]).map(|(a, b)| a * b).sum();
                z[j] -= acc;
            }
            let mut j0 = nc - rem;
            while j0 >= 4 {
                j0 -= 4;
                let lo = j0 + 4;
                let (l0, l1, l2, l3) = (
                    &blk[j0 * nr + lo..(j0 + 1) * nr],
                    &blk[(j0 + 1) * nr + lo..(j0 + 2) * nr],
                    &blk[(j0 + 2) * nr + lo..(j0 + 3) * nr],
                    &blk[(j0 + 3) * nr + lo..(j0 + 4) * nr],
                );
                let zz = &z[lo..];
                let mut acc = [0.0f64; 4];
                for q in 0..zz.len() {
                    let v = zz[q];
                    acc[0] += l0[q] * v;
                    acc[1] += l1[q] * v;
                    acc[2] += l2[q] * v;
                    acc[3] += l3[q] * v;
                }
                for b in (0..4).rev() {
                    let j = j0 + b;
                    let mut a = acc[b];
                    for q in j + 1..lo {
                        a += blk[j * nr + q] * z[q];
                    }
                    z[j] -= a;
                }
            }
            y[f..f + nc].copy_from_slice(&z[..nc]);
        }
        for (k, &v) in y.iter().enumerate() {
            rhs[self.perm[k]] = v;
        }
    }
}
