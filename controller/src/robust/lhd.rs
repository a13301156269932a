//! The optimised Latin-hypercube design of Sec. 7.2: `n` samples in `d` dimensions, one
//! sample in each of the `n` levels of every dimension, optimised for space filling
//! (Morris-Mitchell phi_p) under a bound on the correlation between any two columns.
//!
//! The levels are permutations; a sample sits at a seeded random position inside its level,
//! u_ij = (pi_j(i) - 1 + r_ij) / n. The optimiser works on the level centres: first column
//! swaps that lower the largest |rho| until it is within the bound, then simulated annealing
//! of phi_p over swaps that keep it there. Deterministic for a seed.

use anyhow::{bail, Context, Result};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Settings of the optimiser; the defaults are the readings' proposal for the thesis's
/// 50 x 12 design.
#[derive(Clone, Debug, PartialEq)]
pub struct LhdSettings {
    /// Exponent p of phi_p = (sum_{i<j} d_ij^-p)^(1/p): large p approaches the maximin
    /// criterion (the smallest distance), default 50.
    pub p: f64,
    /// Bound on |rho| between any two columns (Pearson, on the levels), default 0.1.
    pub max_correlation: f64,
    /// Column swaps tried while lowering the correlation, at most (default 200 000).
    pub decorrelate_swaps: usize,
    /// Annealing: swaps tried (default 40 000) and the start temperature as a fraction of
    /// the initial phi_p (default 0.05), cooled geometrically to 1e-4 of it.
    pub anneal_swaps: usize,
    pub start_temperature: f64,
}

impl Default for LhdSettings {
    fn default() -> Self {
        Self {
            p: 50.0,
            max_correlation: 0.1,
            decorrelate_swaps: 200_000,
            anneal_swaps: 40_000,
            start_temperature: 0.05,
        }
    }
}

/// A design: `samples[i][j]` in [0, 1) is sample i's coordinate in dimension j.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    pub samples: Vec<Vec<f64>>,
    /// The seed it was made with.
    pub seed: u64,
    /// phi_p and the largest |rho| of its level centres.
    pub phi_p: f64,
    pub max_correlation: f64,
}

/// Level centres ((level + 0.5) / n) of `levels[j][i]`, column-major.
fn centres(levels: &[Vec<usize>]) -> Vec<Vec<f64>> {
    let n = levels[0].len() as f64;
    levels.iter().map(|c| c.iter().map(|&l| (l as f64 + 0.5) / n).collect()).collect()
}

/// phi_p of the points whose squared pair distances are `d2` (upper triangle), computed
/// relative to the smallest distance so that d^-p does not overflow.
fn phi_from(d2: &[Vec<f64>], p: f64) -> f64 {
    let n = d2.len();
    let mut dmin = f64::INFINITY;
    for (i, row) in d2.iter().enumerate() {
        for &v in &row[i + 1..n] {
            dmin = dmin.min(v.sqrt());
        }
    }
    let mut sum = 0.0;
    for (i, row) in d2.iter().enumerate() {
        for &v in &row[i + 1..n] {
            sum += (dmin / v.sqrt()).powf(p);
        }
    }
    sum.powf(1.0 / p) / dmin
}

fn pair_distances(cols: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = cols[0].len();
    let mut d2 = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in i + 1..n {
            let v: f64 = cols.iter().map(|c| (c[i] - c[j]).powi(2)).sum();
            d2[i][j] = v;
            d2[j][i] = v;
        }
    }
    d2
}

/// Pearson correlation of every column pair of `cols`, all with the same mean and variance
/// (permutations of the same levels).
fn correlations(cols: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let d = cols.len();
    let n = cols[0].len() as f64;
    let mean = cols[0].iter().sum::<f64>() / n;
    let var: f64 = cols[0].iter().map(|x| (x - mean).powi(2)).sum();
    let mut rho = vec![vec![0.0; d]; d];
    for a in 0..d {
        for b in a + 1..d {
            let c: f64 = cols[a].iter().zip(&cols[b]).map(|(x, y)| (x - mean) * (y - mean)).sum::<f64>() / var;
            rho[a][b] = c;
            rho[b][a] = c;
        }
    }
    rho
}

fn max_abs(rho: &[Vec<f64>]) -> f64 {
    rho.iter().enumerate().flat_map(|(a, r)| r[a + 1..].iter().map(|v| v.abs())).fold(0.0, f64::max)
}

/// The working state of the optimiser: the level centres, their pair distances and column
/// correlations, updated in O(n d) per swap.
struct State {
    cols: Vec<Vec<f64>>,
    d2: Vec<Vec<f64>>,
    rho: Vec<Vec<f64>>,
    /// The variance sum of every column (all are permutations of the same levels).
    var: f64,
}

impl State {
    fn new(cols: Vec<Vec<f64>>) -> Self {
        let n = cols[0].len() as f64;
        let mean = cols[0].iter().sum::<f64>() / n;
        let var = cols[0].iter().map(|x| (x - mean).powi(2)).sum();
        Self { d2: pair_distances(&cols), rho: correlations(&cols), cols, var }
    }

    /// Swap rows `a` and `b` of column `k`, updating distances and correlations.
    fn swap(&mut self, k: usize, a: usize, b: usize) {
        let (xa, xb) = (self.cols[k][a], self.cols[k][b]);
        let n = self.cols[0].len();
        for j in 0..n {
            if j == a || j == b {
                continue;
            }
            let xj = self.cols[k][j];
            let da = (xb - xj).powi(2) - (xa - xj).powi(2);
            let db = (xa - xj).powi(2) - (xb - xj).powi(2);
            self.d2[a][j] += da;
            self.d2[j][a] += da;
            self.d2[b][j] += db;
            self.d2[j][b] += db;
        }
        for l in 0..self.cols.len() {
            if l == k {
                continue;
            }
            // sum (x_ik - m)(x_il - m) changes by (x_b - x_a)(x_al - x_bl) over the swap.
            let delta = (xb - xa) * (self.cols[l][a] - self.cols[l][b]) / self.var;
            self.rho[k][l] += delta;
            self.rho[l][k] += delta;
        }
        self.cols[k].swap(a, b);
    }

    /// The largest |rho| over all column pairs.
    fn max_corr(&self) -> f64 {
        max_abs(&self.rho)
    }
}

/// An optimised Latin-hypercube design of `n` samples in `d` dimensions.
pub fn optimized(n: usize, d: usize, seed: u64, s: &LhdSettings) -> Result<Design> {
    if n < 2 || d < 1 {
        bail!("a Latin hypercube needs at least 2 samples and 1 dimension (asked for {n} x {d})");
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut levels: Vec<Vec<usize>> = Vec::with_capacity(d);
    for _ in 0..d {
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            perm.swap(i, rng.random_range(0..=i));
        }
        levels.push(perm);
    }
    let mut st = State::new(centres(&levels));
    let swap_pick = |rng: &mut ChaCha8Rng| {
        let k = rng.random_range(0..d);
        let a = rng.random_range(0..n);
        let mut b = rng.random_range(0..n - 1);
        if b >= a {
            b += 1;
        }
        (k, a, b)
    };
    // Decorrelate: greedy swaps that lower the largest |rho| (d = 1 has none to lower).
    let mut worst = st.max_corr();
    let mut tries = 0;
    while worst > s.max_correlation && tries < s.decorrelate_swaps {
        let (k, a, b) = swap_pick(&mut rng);
        st.swap(k, a, b);
        let now = st.max_corr();
        if now < worst {
            worst = now;
        } else {
            st.swap(k, a, b);
        }
        tries += 1;
    }
    if worst > s.max_correlation {
        bail!(
            "no {n} x {d} design with every |rho| <= {} found in {} swaps (best {worst:.3}); raise the bound",
            s.max_correlation,
            s.decorrelate_swaps
        );
    }
    // Anneal phi_p, keeping the correlation bound.
    let mut phi = phi_from(&st.d2, s.p);
    let (t0, t1) = (s.start_temperature * phi, 1e-4 * phi);
    let cool = if s.anneal_swaps > 1 { (t1 / t0).powf(1.0 / (s.anneal_swaps - 1) as f64) } else { 1.0 };
    let mut temp = t0;
    for _ in 0..s.anneal_swaps {
        let (k, a, b) = swap_pick(&mut rng);
        st.swap(k, a, b);
        let ok = st.max_corr() <= s.max_correlation;
        let next = if ok { phi_from(&st.d2, s.p) } else { f64::INFINITY };
        let accept = ok && (next <= phi || rng.random_range(0.0..1.0) < (-(next - phi) / temp).exp());
        if accept {
            phi = next;
        } else {
            st.swap(k, a, b);
        }
        temp *= cool;
    }
    let max_correlation = max_abs(&correlations(&st.cols));
    let nf = n as f64;
    let mut samples = vec![vec![0.0; d]; n];
    for (j, col) in st.cols.iter().enumerate() {
        for (i, c) in col.iter().enumerate() {
            let level = (c * nf - 0.5).round();
            samples[i][j] = (level + rng.random_range(0.0..1.0)) / nf;
        }
    }
    Ok(Design { samples, seed, phi_p: phi_from(&pair_distances(&st.cols), s.p), max_correlation })
}

impl Design {
    /// The smallest Euclidean distance between two samples (in the unit cube).
    pub fn min_distance(&self) -> f64 {
        let mut d = f64::INFINITY;
        for (i, a) in self.samples.iter().enumerate() {
            for b in &self.samples[i + 1..] {
                d = d.min(a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt());
            }
        }
        d
    }

    /// The largest |rho| (Pearson) between two columns of the samples themselves (the
    /// optimiser bounds it on the level centres; the jitter inside a level moves it a little).
    pub fn sample_max_correlation(&self) -> f64 {
        let d = self.samples.first().map_or(0, Vec::len);
        let cols: Vec<Vec<f64>> = (0..d).map(|j| self.samples.iter().map(|r| r[j]).collect()).collect();
        let n = self.samples.len() as f64;
        let mut worst: f64 = 0.0;
        for a in 0..d {
            for b in a + 1..d {
                let (ma, mb) = (cols[a].iter().sum::<f64>() / n, cols[b].iter().sum::<f64>() / n);
                let cov: f64 = cols[a].iter().zip(&cols[b]).map(|(x, y)| (x - ma) * (y - mb)).sum();
                let va: f64 = cols[a].iter().map(|x| (x - ma).powi(2)).sum();
                let vb: f64 = cols[b].iter().map(|y| (y - mb).powi(2)).sum();
                worst = worst.max((cov / (va * vb).sqrt()).abs());
            }
        }
        worst
    }

    /// Whether every column has one sample in each of the n levels.
    pub fn one_per_level(&self) -> bool {
        let n = self.samples.len();
        let d = self.samples.first().map_or(0, Vec::len);
        (0..d).all(|j| {
            let mut seen = vec![false; n];
            self.samples.iter().all(|r| {
                let l = ((r[j] * n as f64).floor() as usize).min(n - 1);
                !std::mem::replace(&mut seen[l], true)
            })
        })
    }

    /// The design as CSV: a header of the dimension names, then one row per sample.
    pub fn to_csv(&self, names: &[&str]) -> String {
        let mut s = format!(
            "# Latin-hypercube design, seed {}, phi_p {:.6}, max |rho| {:.4}\n",
            self.seed, self.phi_p, self.max_correlation
        );
        s.push_str(&names.join(","));
        s.push('\n');
        for row in &self.samples {
            // Display prints the shortest text that parses back to the same f64.
            let cells: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }

    /// Read a design written by [`Self::to_csv`] (the seed and figures from its comment line).
    pub fn from_csv(text: &str, names: &[&str]) -> Result<Self> {
        let mut lines = text.lines();
        let comment = lines.next().context("empty design file")?;
        let field = |key: &str| -> Result<f64> {
            let rest = comment.split(key).nth(1).with_context(|| format!("no {key} in the design's first line"))?;
            let v = rest.trim().split([',', ' ']).next().unwrap_or("");
            v.parse::<f64>().with_context(|| format!("bad {key} {v:?} in the design's first line"))
        };
        let (seed, phi_p, max_correlation) = (field("seed")? as u64, field("phi_p")?, field("|rho|")?);
        let header = lines.next().context("design file without a header")?;
        if header.split(',').map(str::trim).ne(names.iter().copied()) {
            bail!("design columns {header:?} are not {}", names.join(","));
        }
        let mut samples = Vec::new();
        for (k, line) in lines.enumerate() {
            let row: Vec<f64> = line
                .split(',')
                .map(|c| c.trim().parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .with_context(|| format!("design row {}: not numbers", k + 1))?;
            if row.len() != names.len() || row.iter().any(|v| !(0.0..1.0).contains(v)) {
                bail!("design row {}: {} values in [0, 1) expected", k + 1, names.len());
            }
            samples.push(row);
        }
        Ok(Self { samples, seed, phi_p, max_correlation })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn levels_of(d: &Design, j: usize) -> Vec<usize> {
        let n = d.samples.len() as f64;
        let mut l: Vec<usize> = d.samples.iter().map(|r| (r[j] * n).floor() as usize).collect();
        l.sort();
        l
    }

    #[test]
    fn the_thesis_design_has_one_sample_per_level_and_low_correlation() {
        let d = optimized(50, 12, 7, &LhdSettings::default()).unwrap();
        assert_eq!(d.samples.len(), 50);
        for j in 0..12 {
            assert_eq!(levels_of(&d, j), (0..50).collect::<Vec<_>>(), "column {j}");
        }
        assert!(d.max_correlation <= 0.1 + 1e-12, "{}", d.max_correlation);
        // The jittered samples' correlation stays near the centres' (one level is 0.02 wide).
        let cols: Vec<Vec<f64>> = (0..12).map(|j| d.samples.iter().map(|r| r[j]).collect()).collect();
        let mean: Vec<f64> = cols.iter().map(|c| c.iter().sum::<f64>() / 50.0).collect();
        for a in 0..12 {
            for b in a + 1..12 {
                let (ma, mb) = (mean[a], mean[b]);
                let cov: f64 = cols[a].iter().zip(&cols[b]).map(|(x, y)| (x - ma) * (y - mb)).sum();
                let va: f64 = cols[a].iter().map(|x| (x - ma).powi(2)).sum();
                let vb: f64 = cols[b].iter().map(|y| (y - mb).powi(2)).sum();
                assert!((cov / (va * vb).sqrt()).abs() < 0.15, "columns {a}, {b}");
            }
        }
    }

    #[test]
    fn the_optimiser_fills_space_better_than_random_hypercubes() {
        let s = LhdSettings::default();
        let opt = optimized(50, 12, 3, &s).unwrap();
        // Random Latin hypercubes: the same construction with no decorrelation or annealing.
        let raw = LhdSettings { max_correlation: 1.0, anneal_swaps: 0, ..s.clone() };
        let mut random: Vec<f64> = (0..20).map(|k| optimized(50, 12, 100 + k, &raw).unwrap().phi_p).collect();
        random.sort_by(f64::total_cmp);
        assert!(opt.phi_p < random[0], "optimised {} against the best of 20 random {}", opt.phi_p, random[0]);
    }

    #[test]
    fn a_design_is_deterministic_for_a_seed_and_round_trips_through_csv() {
        let s = LhdSettings { anneal_swaps: 2000, ..Default::default() };
        let a = optimized(20, 4, 11, &s).unwrap();
        assert_eq!(a, optimized(20, 4, 11, &s).unwrap());
        assert_ne!(a.samples, optimized(20, 4, 12, &s).unwrap().samples);
        let names = ["a", "b", "c", "d"];
        let back = Design::from_csv(&a.to_csv(&names), &names).unwrap();
        assert_eq!(back.samples, a.samples);
        assert_eq!(back.seed, 11);
        assert!(Design::from_csv(&a.to_csv(&names), &["a", "b", "c", "x"]).is_err());
        assert!(Design::from_csv("# seed 1, phi_p 1, max |rho| 0\na\n1.5\n", &["a"]).is_err());
    }

    #[test]
    fn incremental_distances_and_correlations_equal_a_fresh_computation() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let levels: Vec<Vec<usize>> = (0..5)
            .map(|_| {
                let mut p: Vec<usize> = (0..15).collect();
                for i in (1..15).rev() {
                    p.swap(i, rng.random_range(0..=i));
                }
                p
            })
            .collect();
        let mut st = State::new(centres(&levels));
        for _ in 0..500 {
            let (k, a, b) = (rng.random_range(0..5), rng.random_range(0..15), rng.random_range(0..15));
            if a != b {
                st.swap(k, a, b);
            }
        }
        let (d2, rho) = (pair_distances(&st.cols), correlations(&st.cols));
        for i in 0..15 {
            for j in 0..15 {
                assert!((st.d2[i][j] - d2[i][j]).abs() < 1e-12);
            }
        }
        for a in 0..5 {
            for b in 0..5 {
                assert!((st.rho[a][b] - rho[a][b]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn impossible_requests_are_refused_with_a_reason() {
        assert!(optimized(1, 3, 0, &LhdSettings::default()).is_err());
        let tight = LhdSettings { max_correlation: 0.0, decorrelate_swaps: 100, ..Default::default() };
        let e = optimized(10, 3, 0, &tight).unwrap_err().to_string();
        assert!(e.contains("raise the bound"), "{e}");
    }
}
