//! The interior-point method's primal-dual KKT matrix and its sparse LDL^T with inertia.
//!
//! ```text
//!   [ W + D_x    J^T ] [dx]   [r_x]
//!   [ J         -D_c ] [dl] = [r_c]
//! ```
//!
//! over the free variables (fixed variables are left out) and every constraint row. W is the
//! Lagrangian Hessian assembled from the NLP's dense blocks, D_x and D_c are diagonals the
//! solver sets every iteration (barrier terms plus regularisation). The sparsity is laid out
//! once per NLP, with a map from every Hessian-block and Jacobian entry to its position, so an
//! iteration only refills values. The factorisation is the sparse LDL^T of [`super::ldl`]
//! (AMD ordering, no pivoting, everything symbolic done once); the signs of D give the
//! inertia, which the solver needs to know the step is a descent direction (Wachter & Biegler
//! 2006, Sec. 3.1).

pub(crate) use super::ldl::Inertia;
use super::ldl::Ldl;
use super::Nlp;

#[derive(Clone)]
pub(crate) struct Kkt {
    pub nf: usize,
    pub m: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    values: Vec<f64>,
    /// Position of each KKT diagonal entry in `values`.
    diag: Vec<usize>,
    /// (block, column-major index in the block, position) of every Hessian contribution.
    hess_scatter: Vec<(usize, usize, usize)>,
    /// Position of each Jacobian entry (or `usize::MAX` for a fixed variable's column).
    jac_pos: Vec<usize>,
    /// The strict upper triangle by rows: row k's entries (column, position in `values`) at
    /// `upper_rows[upper_ptr[k]..upper_ptr[k + 1]]`, columns increasing (for [`Kkt::multiply`]).
    upper_ptr: Vec<usize>,
    upper_rows: Vec<(u32, u32)>,
    ldl: Ldl,
}

impl Kkt {
    /// Lay out the KKT sparsity of `nlp` with the variables `fixed[j]` left out.
    pub fn new<P: Nlp + ?Sized>(nlp: &P, fixed: &[bool]) -> Result<Self, String> {
        let (n, m) = (nlp.n(), nlp.m());
        let mut col_of_var = vec![usize::MAX; n];
        let mut nf = 0;
        for j in 0..n {
            if !fixed[j] {
                col_of_var[j] = nf;
                nf += 1;
            }
        }
        let dim = nf + m;
        // Upper-triangle coordinates (row <= col) of every contribution.
        let mut coords: Vec<(usize, usize)> = (0..dim).map(|j| (j, j)).collect();
        let mut hess_contrib: Vec<(usize, usize, usize, usize)> = Vec::new();
        for (bi, blk) in nlp.hess_blocks().iter().enumerate() {
            for (g, h, li) in blk.upper_entries() {
                let (cg, ch) = (col_of_var[g], col_of_var[h]);
                if cg != usize::MAX && ch != usize::MAX {
                    hess_contrib.push((cg.min(ch), cg.max(ch), bi, li));
                }
            }
        }
        coords.extend(hess_contrib.iter().map(|c| (c.0, c.1)));
        let jac = nlp.jac_structure();
        let jac_used = |&(i, j): &(usize, usize)| j < n && i < m && col_of_var[j] != usize::MAX;
        coords.extend(jac.iter().filter(|e| jac_used(e)).map(|&(i, j)| (col_of_var[j], nf + i)));
        let (colptr, rowval, slot) = super::csc_of_coords(&coords, dim, dim);
        let diag = slot[..dim].to_vec();
        let nh = hess_contrib.len();
        let hess_scatter =
            hess_contrib.iter().zip(&slot[dim..dim + nh]).map(|(&(_, _, bi, li), &p)| (bi, li, p)).collect();
        let mut q = dim + nh;
        let jac_pos = jac
            .iter()
            .map(|e| {
                if jac_used(e) {
                    q += 1;
                    slot[q - 1]
                } else {
                    usize::MAX
                }
            })
            .collect();
        let ldl = Ldl::new(dim, &colptr, &rowval)?;
        log::debug!(
            "kkt dim={dim} nnz(upper)={} nnz(L)={} (multiply-adds, max column) of a factorisation={:?}",
            rowval.len(),
            ldl.nnz_l(),
            ldl.work()
        );
        let values = vec![0.0; rowval.len()];
        if values.len() >= u32::MAX as usize || dim >= u32::MAX as usize {
            return Err("KKT too large for 32-bit indices".into());
        }
        let mut upper_ptr = vec![0usize; dim + 1];
        for c in 0..dim {
            for &r in rowval[colptr[c]..colptr[c + 1]].iter().filter(|&&r| r != c) {
                upper_ptr[r + 1] += 1;
            }
        }
        for k in 0..dim {
            upper_ptr[k + 1] += upper_ptr[k];
        }
        let mut next = upper_ptr[..dim].to_vec();
        let mut upper_rows = vec![(0u32, 0u32); upper_ptr[dim]];
        for c in 0..dim {
            for p in colptr[c]..colptr[c + 1] {
                let r = rowval[p];
                if r != c {
                    upper_rows[next[r]] = (c as u32, p as u32);
                    next[r] += 1;
                }
            }
        }
        Ok(Self { nf, m, colptr, rowval, values, diag, hess_scatter, jac_pos, upper_ptr, upper_rows, ldl })
    }

    pub fn dim(&self) -> usize {
        self.nf + self.m
    }

    /// Fill the matrix: Hessian blocks, Jacobian values and the two diagonals (`dx` over the
    /// free variables, `dc` over the rows; the matrix gets +dx and -dc).
    pub fn fill(&mut self, blocks: &[Vec<f64>], jac: &[f64], dx: &[f64], dc: &[f64]) {
        self.values.fill(0.0);
        for &(bi, li, p) in &self.hess_scatter {
            self.values[p] += blocks[bi][li];
        }
        for (k, &p) in self.jac_pos.iter().enumerate() {
            if p != usize::MAX {
                self.values[p] += jac[k];
            }
        }
        for j in 0..self.nf {
            self.values[self.diag[j]] += dx[j];
        }
        for i in 0..self.m {
            self.values[self.diag[self.nf + i]] -= dc[i];
        }
    }

    /// Subtract `delta` from the diagonal of the constraint block.
    pub fn shift_dual(&mut self, delta: f64) {
        for i in 0..self.m {
            self.values[self.diag[self.nf + i]] -= delta;
        }
    }

    /// Factorise; `None` if a pivot is not finite.
    pub fn factor(&mut self) -> Option<Inertia> {
        self.ldl.factor(&self.values)
    }

    /// Solve with the last factorisation, in place.
    pub fn solve(&mut self, rhs: &mut [f64]) {
        self.ldl.solve(rhs);
    }

    /// y = K x with the matrix as filled (for iterative refinement). Each y_k is summed in a
    /// register: column k's entries of the upper triangle in storage order, then row k's
    /// entries right of the diagonal by increasing column (the order in which the column-wise
    /// loop of [`Kkt::multiply_by_columns`] adds them, so the two agree to the bit).
    pub fn multiply(&self, x: &[f64], y: &mut [f64]) {
        for (k, yk) in y.iter_mut().enumerate().take(self.dim()) {
            let (a, b) = (self.colptr[k], self.colptr[k + 1]);
            let mut s = 0.0;
            for (&r, &v) in self.rowval[a..b].iter().zip(&self.values[a..b]) {
                s += v * x[r];
            }
            for &(c, p) in &self.upper_rows[self.upper_ptr[k]..self.upper_ptr[k + 1]] {
                s += self.values[p as usize] * x[c as usize];
            }
            *yk = s;
        }
    }

    /// y = K x column by column (the reference [`Kkt::multiply`] is tested against).
    #[cfg(test)]
    fn multiply_by_columns(&self, x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for c in 0..self.dim() {
            for p in self.colptr[c]..self.colptr[c + 1] {
                let r = self.rowval[p];
                let v = self.values[p];
                y[r] += v * x[c];
                if r != c {
                    y[c] += v * x[r];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ocp::{catalog, Transcription};
    use std::time::Instant;

    /// Factorisations and solves per timed round of the variants below.
    const TIMING_REPS: usize = 20;

    /// The KKT matrix of `tr` at its initial point from `guess`, the Lagrangian Hessian with
    /// multipliers `lam` on every row, filled with the diagonals `dx` and `dc`; variables whose
    /// bounds meet are left out.
    fn kkt_at_guess<M: crate::ocp::OcpModel>(
        tr: &Transcription<M>,
        guess: &crate::ocp::Guess,
        lam: f64,
        dx: f64,
        dc: f64,
    ) -> Kkt {
        let x = tr.initial_point(guess).unwrap();
        let (n, m) = (tr.n(), tr.m());
        let (mut grad, mut c, mut jac) = (vec![0.0; n], vec![0.0; m], vec![0.0; tr.jac_structure().len()]);
        tr.eval_derivs(&x, &mut grad, &mut c, &mut jac).unwrap();
        let mut blocks: Vec<Vec<f64>> = tr.hess_blocks().iter().map(|b| vec![0.0; b.dim() * b.dim()]).collect();
        tr.eval_hess(&x, 1.0, &vec![lam; m], &mut blocks).unwrap();
        let (mut xl, mut xu) = (vec![0.0; n], vec![0.0; n]);
        tr.var_bounds(&mut xl, &mut xu);
        let fixed: Vec<bool> = (0..n).map(|j| xl[j] >= xu[j]).collect();
        let mut kkt = Kkt::new(tr, &fixed).unwrap();
        let nf = kkt.nf;
        kkt.fill(&blocks, &jac, &vec![dx; nf], &vec![dc; m]);
        kkt
    }

    /// The row-wise product equals the column-wise one to the bit (the interior point's
    /// iterates depend on it through the iterative refinement).
    #[test]
    fn the_row_wise_product_equals_the_column_wise_one_to_the_bit() {
        let p = catalog::ch5_three_region(2, 5);
        let tr = Transcription::new(p.ocp).unwrap();
        let kkt = kkt_at_guess(&tr, &p.guess, 0.3, 0.7, 1e-3);
        let dim = kkt.dim();
        let v: Vec<f64> = (0..dim).map(|i| ((i * 37) % 11) as f64 / 3.0 - 1.7).collect();
        let (mut a, mut b) = (vec![0.0; dim], vec![1.0; dim]);
        kkt.multiply(&v, &mut a);
        kkt.multiply_by_columns(&v, &mut b);
        assert!(a.iter().zip(&b).all(|(p, q)| p.to_bits() == q.to_bits()));
        assert!(a.iter().any(|&p| p != 0.0));
    }

    /// The LDL^T variants on the Ch. 6 (1 x 8) KKT matrix agree (inertia, residual, solution
    /// against the plain up-looking reference), and their times side by side for information
    /// (not asserted; `cargo test --release -p controller kkt_factor_variants -- --nocapture`
    /// prints them; raise [`TIMING_REPS`] for steadier numbers).
    #[test]
    fn kkt_factor_variants_agree_and_are_timed_side_by_side() {
        let p = catalog::ch6_four_region(1, 8);
        let tr = Transcription::new(p.ocp).unwrap();
        let kkt = kkt_at_guess(&tr, &p.guess, 0.1, 1.0, 1e-2);
        let dim = kkt.dim();
        // The reference (plain up-looking, as before the supernode runs), then the runs from
        // supernodes of at least this many columns.
        let mut variants: Vec<(String, Ldl, bool)> = [(usize::MAX, true), (usize::MAX, false), (4, false), (16, false)]
            .iter()
            .map(|&(w, r)| {
                (
                    if r {
                        "reference".to_string()
                    } else if w == usize::MAX {
                        "no runs".to_string()
                    } else {
                        format!("runs from {w} columns")
                    },
                    Ldl::with_wide(dim, &kkt.colptr, &kkt.rowval, w).unwrap(),
                    r,
                )
            })
            .collect();
        let reps = TIMING_REPS;
        let mut best = vec![f64::INFINITY; variants.len()];
        let mut best_s = vec![f64::INFINITY; variants.len()];
        let mut rhs = vec![0.0; dim];
        for _round in 0..3 {
            for (v, (_, ldl, r)) in variants.iter_mut().enumerate() {
                let t0 = Instant::now();
                for _ in 0..reps {
                    std::hint::black_box(if *r { ldl.factor_reference(&kkt.values) } else { ldl.factor(&kkt.values) });
                }
                best[v] = best[v].min(t0.elapsed().as_secs_f64() / reps as f64);
                let t0 = Instant::now();
                for r in 0..reps {
                    rhs.iter_mut().enumerate().for_each(|(i, x)| *x = ((i + r) % 7) as f64 - 3.0);
                    ldl.solve(&mut rhs);
                }
                best_s[v] = best_s[v].min(t0.elapsed().as_secs_f64() / reps as f64);
            }
        }
        let mut x0 = vec![0.0; dim];
        let mut inertia0 = None;
        for (v, (name, ldl, r)) in variants.iter_mut().enumerate() {
            let inertia = if *r { ldl.factor_reference(&kkt.values) } else { ldl.factor(&kkt.values) }.unwrap();
            let b: Vec<f64> = (0..dim).map(|i| (i % 7) as f64 - 3.0).collect();
            let mut xs = b.clone();
            ldl.solve(&mut xs);
            let mut r = vec![0.0; dim];
            kkt.multiply(&xs, &mut r);
            let res = r.iter().zip(&b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            if v == 0 {
                x0 = xs.clone();
            }
            let dx = xs.iter().zip(&x0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            eprintln!(
                "{name}: factor {:.1} us, solve {:.1} us, {inertia:?}, residual {res:.1e}, |x - x_ref| {dx:.1e}",
                best[v] * 1e6,
                best_s[v] * 1e6
            );
            assert!(res < 1e-8, "{name}: residual {res:e}");
            assert!(dx <= 1e-8 * x0.iter().fold(1.0f64, |a, b| a.max(b.abs())), "{name}: |x - x_ref| {dx:e}");
            let i0 = *inertia0.get_or_insert(inertia);
            assert_eq!(format!("{inertia:?}"), format!("{i0:?}"), "{name}: inertia");
        }
    }
}
