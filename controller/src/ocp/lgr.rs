//! Legendre-Gauss-Radau collocation data: nodes, quadrature weights and the differentiation matrix.

/// LGR data for one interval with `n` collocation points on [-1, 1) (tau_0 = -1) plus the
/// non-collocated end point tau_n = +1 used as a support point of the state polynomial (5.23).
#[derive(Clone, Debug)]
pub struct Lgr {
    /// Collocation points tau_0..tau_{n-1} (ascending, tau_0 = -1).
    pub nodes: Vec<f64>,
    /// Quadrature weights w_k, exact for polynomials of degree 2n - 2.
    pub weights: Vec<f64>,
    /// Differentiation matrix D (n rows, n + 1 columns, row-major): D[k][j] = L_j'(tau_k)
    /// over the support points [tau_0, ..., tau_{n-1}, 1].
    pub diff: Vec<f64>,
}

/// Legendre polynomial P_n(x) and P_{n-1}(x) by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    if n == 0 {
        return (1.0, 0.0);
    }
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    (p1, p0)
}

impl Lgr {
    /// LGR data with `n >= 1` collocation points.
    pub fn new(n: usize) -> Self {
        let n = n.max(1);
        let mut nodes = vec![-1.0; n];
        // Interior roots of P_{n-1} + P_n by Newton from the Chebyshev-Gauss-Radau points.
        for (k, node) in nodes.iter_mut().enumerate().skip(1) {
            let mut x = -(2.0 * std::f64::consts::PI * k as f64 / (2 * n - 1) as f64).cos();
            for _ in 0..100 {
                let (pn, pn1) = legendre(n, x);
                let (pn1_, pn2) = if n >= 1 { legendre(n - 1, x) } else { (1.0, 0.0) };
                debug_assert!((pn1_ - pn1).abs() < 1e-12);
                let q = pn + pn1;
                // P_m'(x) = m (x P_m - P_{m-1}) / (x^2 - 1)
                let nf = n as f64;
                let dpn = nf * (x * pn - pn1) / (x * x - 1.0);
                let dpn1 = (nf - 1.0) * (x * pn1 - pn2) / (x * x - 1.0);
                let dx = q / (dpn + dpn1);
                x -= dx;
                if dx.abs() < 1e-15 {
                    break;
                }
            }
            *node = x;
        }
        nodes.sort_by(|a, b| a.total_cmp(b));
        let nf = n as f64;
        let weights = nodes
            .iter()
            .enumerate()
            .map(|(k, &t)| {
                if k == 0 {
                    2.0 / (nf * nf)
                } else {
                    let (_, pn1) = legendre(n, t);
                    (1.0 - t) / (nf * nf * pn1 * pn1)
                }
            })
            .collect();
        let mut support = nodes.clone();
        support.push(1.0);
        let m = n + 1;
        let bary: Vec<f64> = (0..m)
            .map(|j| 1.0 / (0..m).filter(|&l| l != j).map(|l| support[j] - support[l]).product::<f64>())
            .collect();
        let mut diff = vec![0.0; n * m];
        for k in 0..n {
            let mut diag = 0.0;
            for j in 0..m {
                if j != k {
                    let v = bary[j] / bary[k] / (support[k] - support[j]);
                    diff[k * m + j] = v;
                    diag -= v;
                }
            }
            diff[k * m + k] = diag;
        }
        Self { nodes, weights, diff }
    }

    /// Number of collocation points.
    pub fn n(&self) -> usize {
        self.nodes.len()
    }

    /// D[k][j].
    #[inline]
    pub fn d(&self, k: usize, j: usize) -> f64 {
        self.diff[k * (self.nodes.len() + 1) + j]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lgr_quadrature_and_differentiation_are_exact() {
        for n in 1..=25 {
            let l = Lgr::new(n);
            // quadrature exact to degree 2n - 2
            for p in 0..=(2 * n - 2) {
                let q: f64 = l.nodes.iter().zip(&l.weights).map(|(t, w)| w * t.powi(p as i32)).sum();
                let exact = if p % 2 == 0 { 2.0 / (p as f64 + 1.0) } else { 0.0 };
                assert!((q - exact).abs() < 1e-12, "n={n} p={p} q={q}");
            }
            // D exact for polynomials of degree n
            let mut s = l.nodes.clone();
            s.push(1.0);
            for k in 0..n {
                let dp: f64 = (0..=n).map(|j| l.d(k, j) * s[j].powi(n as i32)).sum();
                let ex = n as f64 * l.nodes[k].powi(n as i32 - 1);
                assert!((dp - ex).abs() < 1e-9 * (1.0 + ex.abs()), "n={n} k={k}");
            }
        }
    }
}
