//! A primal-dual interior-point NLP solver with a filter line search (the algorithm of
//! IPOPT: Wachter & Biegler, Math. Program. 106, 2006), on the same [`Nlp`] trait as the SQP.
//!
//! One sparse LDL^T of the KKT matrix per iteration with the exact Lagrangian Hessian,
//! convexified by an inertia correction (a multiple of the identity on the primal block)
//! instead of the SQP's per-block eigenvalue clipping, so the local convergence is that of
//! Newton's method. Inequality rows get slacks; fixed variables are left out of the KKT.
//!
//! Outcomes are the solver-neutral [`Status`] and [`NlpResult`] (`nlp::result`), as the SQP's.
//! The barrier update (`barrier.rs`) is by default the monotone Fiacco-McCormick rule; IPOPT's
//! adaptive one (free mode with Mehrotra's probing oracle, monotone mode where progress
//! stalls) is a setting, for cold and warm starts separately. Where the line search finds no
//! acceptable step, a feasibility restoration phase (`restoration.rs`: Levenberg-Marquardt
//! steps on the violation, simpler than IPOPT's restoration NLP) looks for a point the filter
//! accepts, or ends the solve `Infeasible` at a stationary point of the violation; a setting,
//! on by default, off in the MPC. A violation that stops decreasing while the steps only serve
//! feasibility also ends as `Infeasible`. No NLP scaling (the OCPs are scaled by their
//! formulations).
//!
//! Layout: `solver.rs` runs one solve (`Run`: the set-up, then per iteration the termination
//! tests, the barrier update, the KKT factorisation with the inertia correction
//! (`inertia.rs`), the step (`step.rs`), the filter line search with second-order corrections
//! (`linesearch.rs`, `filter.rs`), the restoration phase and the update of the iterate);
//! `workspace.rs` holds the problem's structure and the scratch space, allocated once per solve
//! and reused by every iteration; `iterate.rs` the iterate, its KKT residuals and its update;
//! `bounds.rs` the bounded sides and the fraction to the boundary.

mod barrier;
mod bounds;
mod filter;
mod inertia;
mod iterate;
mod linesearch;
mod restoration;
mod settings;
mod solver;
mod step;
mod workspace;

pub use settings::{IpmSettings, IpmSettingsBuilder, MuOracle, MuStrategy};

use super::kkt_cache::KktCache;
use super::result::{NlpResult, WarmStart};
use super::Nlp;
use std::sync::Arc;

/// The interior-point solver. Clones share the cache of analysed KKT matrices.
#[derive(Clone)]
pub struct IpmSolver {
    pub settings: IpmSettings,
    cache: Arc<KktCache>,
}

impl IpmSolver {
    /// A solver with a cache of its own (sixteen sparsity patterns).
    pub fn new(settings: IpmSettings) -> Self {
        Self::with_cache(settings, Arc::new(KktCache::default()))
    }

    /// A solver that keeps its KKT analyses in `cache`, which other solvers may share (an MPC
    /// keeps one for all its steps and threads).
    pub fn with_cache(settings: IpmSettings, cache: Arc<KktCache>) -> Self {
        Self { settings, cache }
    }

    /// The cache of analysed KKT matrices.
    pub fn cache(&self) -> &Arc<KktCache> {
        &self.cache
    }

    /// Solve from `warm.x`; with `warm.lambda` (and `warm.z_bounds`) the point is pushed into
    /// the bounds by `bound_push_warm` only and the barrier starts where that point is centred
    /// (its mean complementarity, within [`IpmSettings::mu_warm_min`, `IpmSettings::mu_init_warm`]).
    pub fn solve<P: Nlp + ?Sized>(&self, nlp: &P, warm: &WarmStart) -> NlpResult {
        solver::solve(nlp, &self.settings, &self.cache, warm)
    }
}

#[cfg(test)]
mod tests {
    use super::bounds::{fraction_to_boundary, mult_fraction};
    use super::filter::Current;
    use super::*;
    use crate::nlp::result::Status;
    use crate::nlp::{HessBlock, NonFinite};

    /// min a x0^2 + x0 x1 - x1   s.t. x0 + x1 = 1 (twice when `duplicate`), x0^2 + x1^2 <= 4,
    /// -3 <= x <= 3: with a < 0 the objective is concave along the constraint, so the Newton
    /// matrix needs the inertia correction; a duplicated row makes the Jacobian rank deficient.
    struct Tiny {
        a: f64,
        duplicate: bool,
        /// Upper bound of x0^2 + x1^2 (4; below 0.5 the problem is infeasible).
        disc: f64,
        /// Its lower bound (none).
        disc_lo: f64,
        jac: Vec<(usize, usize)>,
        blocks: Vec<HessBlock>,
    }

    impl Tiny {
        fn new(a: f64, duplicate: bool) -> Self {
            let m = if duplicate { 3 } else { 2 };
            let jac = (0..m).flat_map(|i| [(i, 0), (i, 1)]).collect();
            Self {
                a,
                duplicate,
                disc: 4.0,
                disc_lo: f64::NEG_INFINITY,
                jac,
                blocks: vec![HessBlock { coords: vec![vec![0], vec![1]] }],
            }
        }
        fn rows(&self, x: &[f64], c: &mut [f64]) {
            c[0] = x[0] + x[1];
            c[1] = x[0] * x[0] + x[1] * x[1];
            if self.duplicate {
                c[2] = x[0] + x[1];
            }
        }
    }

    impl Nlp for Tiny {
        fn n(&self) -> usize {
            2
        }
        fn m(&self) -> usize {
            if self.duplicate {
                3
            } else {
                2
            }
        }
        fn var_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
            lo.fill(-3.0);
            hi.fill(3.0);
        }
        fn con_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
            lo[0] = 1.0;
            hi[0] = 1.0;
            lo[1] = self.disc_lo;
            hi[1] = self.disc;
            if self.duplicate {
                lo[2] = 1.0;
                hi[2] = 1.0;
            }
        }
        fn jac_structure(&self) -> &[(usize, usize)] {
            &self.jac
        }
        fn hess_blocks(&self) -> &[HessBlock] {
            &self.blocks
        }
        fn eval(&self, x: &[f64], c: &mut [f64]) -> Result<f64, NonFinite> {
            self.rows(x, c);
            Ok(self.a * x[0] * x[0] + x[0] * x[1] - x[1])
        }
        fn eval_derivs(&self, x: &[f64], g: &mut [f64], c: &mut [f64], j: &mut [f64]) -> Result<f64, NonFinite> {
            g[0] = 2.0 * self.a * x[0] + x[1];
            g[1] = x[0] - 1.0;
            let v = [1.0, 1.0, 2.0 * x[0], 2.0 * x[1], 1.0, 1.0];
            j.copy_from_slice(&v[..j.len()]);
            self.eval(x, c)
        }
        fn eval_hess(&self, _x: &[f64], sigma: f64, l: &[f64], b: &mut [Vec<f64>]) -> Result<(), NonFinite> {
            // d2/dx2 of sigma f + l1 (x0^2 + x1^2), column-major 2 x 2.
            b[0].copy_from_slice(&[2.0 * self.a * sigma + 2.0 * l[1], sigma, sigma, 2.0 * l[1]]);
            Ok(())
        }
    }

    /// On x1 = 1 - x0 the objective is (a - 1) x0^2 + 2 x0 - 1 and the disc leaves
    /// x0 in [(1 - sqrt 7)/2, (1 + sqrt 7)/2]: the minimum is at an end or the stationary point.
    fn exact_minimum(a: f64) -> f64 {
        let f = |x0: f64| (a - 1.0) * x0 * x0 + 2.0 * x0 - 1.0;
        let (lo, hi) = ((1.0 - 7f64.sqrt()) / 2.0, (1.0 + 7f64.sqrt()) / 2.0);
        let mut best = f(lo).min(f(hi));
        if a > 1.0 {
            let xs = -1.0 / (a - 1.0);
            if (lo..=hi).contains(&xs) {
                best = best.min(f(xs));
            }
        }
        best
    }

    /// A row whose bounds cross (lo > hi, as an OCP's region rows can when the margin eats
    /// the region) has no feasible point: `Infeasible` from the start, cold and warm, where
    /// pushing the slack inside its bounds once panicked (`clamp` with min > max).
    #[test]
    fn crossed_bounds_are_infeasible_not_a_panic() {
        let nlp = Tiny { disc: 4.9e-4, disc_lo: 7.8e-4, ..Tiny::new(2.0, false) };
        let warm = WarmStart { x: vec![0.3, 0.1], lambda: vec![0.1, 0.2], ..Default::default() };
        for w in [WarmStart { x: vec![0.3, 0.1], ..Default::default() }, warm] {
            let r = IpmSolver::new(IpmSettings::default()).solve(&nlp, &w);
            assert_eq!(r.status, Status::Infeasible, "{:?}", r.stats);
            assert_eq!(r.stats.iterations, 0);
        }
    }

    /// Both barrier updates: the adaptive one needs the restoration phase on a = -1 (its
    /// free mode drives the iterate against the disc's bound far from feasibility).
    #[test]
    fn nonconvex_and_rank_deficient_problems_converge_to_the_minimum() {
        for strategy in [MuStrategy::Monotone, MuStrategy::Adaptive] {
            for (a, duplicate) in [(2.0, false), (-1.0, false), (-1.0, true), (2.0, true)] {
                let nlp = Tiny::new(a, duplicate);
                let settings = IpmSettings { mu_strategy: strategy, ..Default::default() };
                let r = IpmSolver::new(settings).solve(&nlp, &WarmStart { x: vec![0.3, 0.1], ..Default::default() });
                assert_eq!(
                    r.status,
                    Status::Converged,
                    "{strategy:?}, a = {a}, duplicate = {duplicate}: {:?}",
                    r.stats
                );
                let best = exact_minimum(a);
                assert!(
                    (r.objective - best).abs() < 1e-7 * best.abs().max(1.0),
                    "a = {a}: J = {} against {best}",
                    r.objective
                );
                assert!((r.x[0] + r.x[1] - 1.0).abs() < 1e-8);
                if strategy == MuStrategy::Adaptive && a < 0.0 {
                    assert!(r.stats.restoration_iterations > 0, "{:?}", r.stats);
                }
                if a < 0.0 || duplicate {
                    // The corrections cost factorisations beyond one per iteration (plus the
                    // least-squares multipliers'): the inertia test did reject matrices.
                    assert!(r.stats.kkt_factorizations as usize > r.stats.iterations + 1, "{:?}", r.stats);
                }
            }
        }
    }

    #[test]
    fn a_warm_start_at_the_solution_returns_in_a_few_iterations() {
        for strategy in [MuStrategy::Monotone, MuStrategy::Adaptive] {
            let nlp = Tiny::new(-1.0, false);
            let s =
                IpmSolver::new(IpmSettings { mu_strategy: strategy, mu_strategy_warm: strategy, ..Default::default() });
            let r = s.solve(&nlp, &WarmStart { x: vec![0.3, 0.1], ..Default::default() });
            assert_eq!(r.status, Status::Converged, "{strategy:?} cold: {:?}", r.stats);
            let r2 = s.solve(&nlp, &r.warm_start());
            assert_eq!(r2.status, Status::Converged, "{strategy:?}: {:?}", r2.stats);
            assert!(r2.stats.iterations <= 5, "{strategy:?}: {} iterations", r2.stats.iterations);
            assert!((r2.objective - r.objective).abs() < 1e-7);
        }
    }

    /// x0 + x1 = 1 and x0^2 + x1^2 <= 0.2 have no common point (the line's nearest point has
    /// 0.5): both barrier updates end `Infeasible` in a few iterations, the restoration phase
    /// finding the violation stationary at the least-squares point of the two rows,
    /// x0 = x1 = t with 16 t^3 + 6.4 t - 4 = 0, t = 0.4284.
    #[test]
    fn an_infeasible_problem_ends_infeasible_quickly() {
        for strategy in [MuStrategy::Monotone, MuStrategy::Adaptive] {
            let mut nlp = Tiny::new(-1.0, false);
            nlp.disc = 0.2;
            let r = IpmSolver::new(IpmSettings { mu_strategy: strategy, ..Default::default() })
                .solve(&nlp, &WarmStart { x: vec![0.3, 0.1], ..Default::default() });
            assert_eq!(r.status, Status::Infeasible, "{strategy:?}: {:?}", r.stats);
            assert!(r.stats.iterations + r.stats.restoration_iterations <= 60, "{strategy:?}: {:?}", r.stats);
            assert!(r.stats.restoration_iterations > 0, "{strategy:?}: {:?}", r.stats);
            let t = 0.428416;
            assert!((16.0 * t * t * t + 6.4 * t - 4.0f64).abs() < 1e-3);
            assert!((r.x[0] - t).abs() < 1e-2 && (r.x[1] - t).abs() < 1e-2, "{strategy:?}: x = {:?}", r.x);
        }
    }

    #[test]
    fn filter_rejects_dominated_points_and_accepts_armijo_steps() {
        let filter = [(1.0, 0.0)];
        // Dominated by the entry: worse in both.
        assert_eq!(
            filter::filter_verdict(
                &Current { theta: 2.0, phi: 1.0, gphi_d: -1.0, theta_min: 1e-4, theta_max: 1e4 },
                1.5,
                0.5,
                1.0,
                &filter
            ),
            None
        );
        // Less violation than the current point: h-type acceptance.
        assert_eq!(
            filter::filter_verdict(
                &Current { theta: 2.0, phi: 1.0, gphi_d: -1.0, theta_min: 1e-4, theta_max: 1e4 },
                0.5,
                1.2,
                1.0,
                &[]
            ),
            Some(false)
        );
        // Nearly feasible, descent direction, Armijo decrease: f-type.
        assert_eq!(
            filter::filter_verdict(
                &Current { theta: 1e-8, phi: 1.0, gphi_d: -1.0, theta_min: 1e-4, theta_max: 1e4 },
                1e-8,
                0.5,
                1.0,
                &[]
            ),
            Some(true)
        );
        // Above theta_max: rejected.
        assert_eq!(
            filter::filter_verdict(
                &Current { theta: 1.0, phi: 1.0, gphi_d: -1.0, theta_min: 1e-4, theta_max: 1e4 },
                2e4,
                0.0,
                1.0,
                &[]
            ),
            None
        );
    }

    #[test]
    fn fraction_to_the_boundary_keeps_the_iterate_inside() {
        let (lo, hi) = (vec![0.0, f64::NEG_INFINITY], vec![1.0, 2.0]);
        let (has_lo, has_hi) = (vec![true, false], vec![true, true]);
        // v0 = 0.5 moving down by 1: reaches 0 at 0.5; with tau = 0.99 the step is 0.495.
        let a = fraction_to_boundary(0.99, &[0.5, 1.0], &[-1.0, 0.5], &lo, &hi, &has_lo, &has_hi);
        assert!((a - 0.495).abs() < 1e-12, "{a}");
        assert_eq!(mult_fraction(0.99, &[1.0], &[0.5], &[true]), 1.0);
    }
}
