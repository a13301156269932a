//! Sparse nonlinear programs and their two solvers.
//!
//! The problem data is the [`Nlp`] trait: bounds, a fixed Jacobian sparsity, and a Lagrangian
//! Hessian given as a sum of small dense blocks (one per collocation node for an OCP).
//! - [`SqpSolver`] (`sqp`, `qp`, `psd`): SQP with Clarabel QP subproblems; each Hessian block
//!   is made positive semidefinite on its own before the QP is assembled; elastic mode for
//!   inconsistent linearisations.
//! - [`IpmSolver`] (`ipm`, `kkt`): IPOPT's primal-dual interior-point method with a filter line
//!   search; one sparse LDL^T of the KKT matrix per iteration with the exact Hessian and an
//!   inertia correction. The KKT matrix's symbolic analysis is kept per sparsity pattern
//!   ([`KktCache`]) for the next solve of the same structure.
//!
//! Both return the solver-neutral [`NlpResult`] with a [`Status`] (`result`); [`NlpSettings`]
//! picks one ([`NlpSolverKind`]) and owns the interior-point-then-SQP chain (`dispatch`).

/// The builder of a settings struct: one setter per named field, then `build`.
macro_rules! settings_builder {
    ($builder:ident => $settings:ident { $($name:ident : $t:ty),* $(,)? }) => {
        impl $builder {
            $(pub fn $name(mut self, v: $t) -> Self { self.0.$name = v; self })*
            pub fn build(self) -> $settings { self.0 }
        }
    };
}

mod dispatch;
/// One line of a solver's iteration trace: on stderr with the solver's `verbose` setting (for
/// the debugging examples), else through `log` at debug level (`agv -vv`).
macro_rules! trace_iteration {
    ($verbose:expr, $($arg:tt)*) => {
        if $verbose {
            eprintln!($($arg)*)
        } else {
            log::debug!($($arg)*)
        }
    };
}

pub mod ipm;
mod kkt;
pub mod kkt_cache;
mod ldl;
pub mod psd;
pub mod qp;
pub mod result;
pub mod sqp;

pub use dispatch::NlpSettings;
pub use ipm::{IpmSettings, IpmSettingsBuilder, IpmSolver, MuOracle, MuStrategy};
pub use kkt_cache::KktCache;
pub use result::{NlpResult, NlpStats, Residuals, Status, WarmStart};
pub use sqp::{SqpSettings, SqpSettingsBuilder, SqpSolver};

/// Which NLP solver an OCP is handed to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum NlpSolverKind {
    /// SQP with Clarabel QPs and per-block PSD clipping (SqpSolver).
    #[default]
    Sqp,
    /// Primal-dual interior point with the exact Hessian (IpmSolver).
    Ipm,
    /// The interior point, then the SQP from the same start where it fails.
    IpmSqp,
}

/// A model or NLP function produced a NaN or an infinity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("non-finite value from a model evaluation")]
pub struct NonFinite;

/// One dense block of the Lagrangian Hessian.
///
/// The block is a Hessian with respect to local coordinates w_0..w_{k-1}; local coordinate i
/// is the sum of the global variables `coords[i]` (usually exactly one; an OCP's Mayer term
/// uses the horizon T_p = sum of the phase durations as one coordinate). The variable sets of
/// different coordinates of a block are disjoint.
#[derive(Clone, Debug)]
pub struct HessBlock {
    pub coords: Vec<Vec<usize>>,
}

impl HessBlock {
    pub fn dim(&self) -> usize {
        self.coords.len()
    }

    /// Every contribution of the block to the global Hessian's upper triangle, once:
    /// (global variable g, global variable h, column-major index of the block entry); the
    /// caller orders (g, h) into its own triangle.
    pub fn upper_entries(&self) -> Vec<(usize, usize, usize)> {
        let k = self.dim();
        let mut out = Vec::new();
        for j in 0..k {
            for i in 0..=j {
                for &g in &self.coords[i] {
                    for &h in &self.coords[j] {
                        if i == j && g > h {
                            continue;
                        }
                        out.push((g, h, j * k + i));
                    }
                }
            }
        }
        out
    }
}

/// min f(x)  s.t.  c_lo <= c(x) <= c_hi,  x_lo <= x <= x_hi.
///
/// Equal lower and upper bounds mark equalities. The Lagrangian is
/// L = sigma f + lambda^T c (lambda > 0 where the upper bound is active).
pub trait Nlp {
    /// Number of variables.
    fn n(&self) -> usize;
    /// Number of constraints.
    fn m(&self) -> usize;
    /// Variable bounds (may be infinite).
    fn var_bounds(&self, lo: &mut [f64], hi: &mut [f64]);
    /// Constraint bounds (may be infinite).
    fn con_bounds(&self, lo: &mut [f64], hi: &mut [f64]);
    /// (row, column) of each structural Jacobian entry, in the order `eval_derivs` fills them.
    fn jac_structure(&self) -> &[(usize, usize)];
    /// The Hessian blocks, in the order `eval_hess` fills them.
    fn hess_blocks(&self) -> &[HessBlock];
    /// Objective and constraints.
    fn eval(&self, x: &[f64], c: &mut [f64]) -> Result<f64, NonFinite>;
    /// Objective, gradient, constraints and Jacobian values.
    fn eval_derivs(&self, x: &[f64], grad: &mut [f64], c: &mut [f64], jac: &mut [f64]) -> Result<f64, NonFinite>;
    /// Dense column-major blocks of the Hessian of sigma f + lambda^T c.
    fn eval_hess(&self, x: &[f64], sigma: f64, lambda: &[f64], blocks: &mut [Vec<f64>]) -> Result<(), NonFinite>;
}

/// Column pointers and row indices of a CSC pattern from (row, column) pairs sorted by
/// column, then row, without duplicates.
pub(crate) fn csc_pattern(pos: &[(usize, usize)], ncols: usize) -> (Vec<usize>, Vec<usize>) {
    let mut colptr = vec![0usize; ncols + 1];
    for &(_, c) in pos {
        colptr[c + 1] += 1;
    }
    for j in 0..ncols {
        colptr[j + 1] += colptr[j];
    }
    (colptr, pos.iter().map(|p| p.0).collect())
}

/// The CSC pattern (rows sorted, duplicates merged) of the entries `coords` = (row, column)
/// of a matrix with `ncols` columns, and the position of every entry of `coords` in it.
/// Two counting sorts (by row, then stably by column): linear in the entries.
pub(crate) fn csc_of_coords(
    coords: &[(usize, usize)],
    nrows: usize,
    ncols: usize,
) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let bucket = |key: &dyn Fn(usize) -> usize, order: &[usize], len: usize| {
        let mut start = vec![0usize; len + 1];
        for &k in order {
            start[key(k) + 1] += 1;
        }
        for j in 0..len {
            start[j + 1] += start[j];
        }
        let mut out = vec![0usize; order.len()];
        for &k in order {
            let b = &mut start[key(k)];
            out[*b] = k;
            *b += 1;
        }
        out
    };
    let all: Vec<usize> = (0..coords.len()).collect();
    let by_row = bucket(&|k| coords[k].0, &all, nrows);
    let sorted = bucket(&|k| coords[k].1, &by_row, ncols);
    let mut colptr = vec![0usize; ncols + 1];
    let mut rowval = Vec::with_capacity(coords.len());
    let mut slot = vec![0usize; coords.len()];
    let mut last = (usize::MAX, usize::MAX);
    for &k in &sorted {
        let (r, c) = coords[k];
        if (r, c) != last {
            rowval.push(r);
            colptr[c + 1] += 1;
            last = (r, c);
        }
        slot[k] = rowval.len() - 1;
    }
    for j in 0..ncols {
        colptr[j + 1] += colptr[j];
    }
    (colptr, rowval, slot)
}

/// Position of entry (r, c) in a CSC pattern (the entry must exist).
pub(crate) fn csc_find(colptr: &[usize], rowval: &[usize], r: usize, c: usize) -> usize {
    let (lo, hi) = (colptr[c], colptr[c + 1]);
    lo + rowval[lo..hi].binary_search(&r).unwrap_or(0)
}

/// Every value finite?
pub(crate) fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The counting-sort layout equals the sort-and-deduplicate one it replaced, entry for
    /// entry, with every coordinate's position pointing at its own (row, column).
    #[test]
    fn csc_of_coords_sorts_merges_and_places_every_entry() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = |k: usize| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % k as u64) as usize
        };
        let (nrows, ncols) = (37, 23);
        let coords: Vec<(usize, usize)> = (0..400).map(|_| (next(nrows), next(ncols))).collect();
        let (colptr, rowval, slot) = csc_of_coords(&coords, nrows, ncols);
        let mut pos = coords.clone();
        pos.sort_unstable_by_key(|&(r, c)| (c, r));
        pos.dedup();
        let (cp, rv) = csc_pattern(&pos, ncols);
        assert_eq!((&colptr, &rowval), (&cp, &rv));
        for (k, &(r, c)) in coords.iter().enumerate() {
            assert_eq!(slot[k], csc_find(&colptr, &rowval, r, c));
            assert_eq!(rowval[slot[k]], r);
            assert!((colptr[c]..colptr[c + 1]).contains(&slot[k]));
        }
    }
}
