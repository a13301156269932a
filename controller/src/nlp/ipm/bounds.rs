//! Rows, bounds and the fraction-to-the-boundary rule of the barrier problem.

/// How a constraint row enters the barrier problem.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum RowKind {
    /// c_i(x) = c_lo_i.
    Eq,
    /// c_i(x) - s_i = 0 with c_lo_i <= s_i <= c_hi_i (one bound may be infinite).
    Ineq,
    /// No finite bound: the row is ignored, its multiplier stays 0.
    Free,
}

/// One side of a bounded quantity (a variable or a slack): value - bound >= 0 or
/// bound - value >= 0, with its multiplier.
pub(super) struct Side {
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    pub has_lo: Vec<bool>,
    pub has_hi: Vec<bool>,
}

/// Values of a bounded quantity and the multipliers of its lower and upper sides (or their
/// steps).
#[derive(Clone, Copy)]
pub(super) struct Values<'a> {
    pub v: &'a [f64],
    pub z_lo: &'a [f64],
    pub z_hi: &'a [f64],
}

impl Side {
    pub fn new(lo: Vec<f64>, hi: Vec<f64>, active: &[bool]) -> Self {
        let has_lo = lo.iter().zip(active).map(|(v, &a)| a && v.is_finite()).collect();
        let has_hi = hi.iter().zip(active).map(|(v, &a)| a && v.is_finite()).collect();
        Self { lo, hi, has_lo, has_hi }
    }
    /// Whether some quantity's bounds cross (lower above upper): no value satisfies them.
    pub fn crossed(&self) -> bool {
        self.lo.iter().zip(&self.hi).any(|(l, h)| l > h)
    }
    /// Move v strictly inside its bounds (IPOPT's bound_push / bound_frac, Sec. 3.6).
    pub fn push_inside(&self, j: usize, v: f64, push: f64) -> f64 {
        let (l, h) = (self.lo[j], self.hi[j]);
        let (hl, hh) = (self.has_lo[j], self.has_hi[j]);
        let mut v = v;
        if hl && hh {
            let pl = (push * l.abs().max(1.0)).min(push * (h - l));
            let ph = (push * h.abs().max(1.0)).min(push * (h - l));
            // Crossed bounds (l > h) are refused before the solve starts; keep to the middle.
            v = if l + pl <= h - ph { v.clamp(l + pl, h - ph) } else { 0.5 * (l + h) };
        } else if hl {
            v = v.max(l + push * l.abs().max(1.0));
        } else if hh {
            v = v.min(h - push * h.abs().max(1.0));
        }
        v
    }
    pub fn gap_lo(&self, j: usize, v: f64) -> f64 {
        v - self.lo[j]
    }
    pub fn gap_hi(&self, j: usize, v: f64) -> f64 {
        self.hi[j] - v
    }
    /// Sum of gap * z over the bounded sides, for the values `v` and signed multipliers `w`
    /// (w < 0 acts on a lower bound, w > 0 on an upper one), and the number of sides.
    pub fn complementarity_sum(&self, v: &[f64], w: impl Fn(usize) -> f64) -> (f64, usize) {
        let (mut sum, mut count) = (0.0, 0);
        for (j, &vj) in v.iter().enumerate() {
            if self.has_lo[j] {
                sum += self.gap_lo(j, vj) * (-w(j)).max(0.0);
                count += 1;
            }
            if self.has_hi[j] {
                sum += self.gap_hi(j, vj) * w(j).max(0.0);
                count += 1;
            }
        }
        (sum, count)
    }
    /// The multipliers of the bounded sides from signed `w`, each raised to at least
    /// `mu0 / gap` (so gap * z >= mu0: centred for mu0 where the bound is inactive).
    pub fn centred_multipliers(
        &self,
        v: &[f64],
        w: impl Fn(usize) -> f64,
        mu0: f64,
        z_lo: &mut [f64],
        z_hi: &mut [f64],
    ) {
        for j in 0..v.len() {
            if self.has_lo[j] {
                z_lo[j] = (-w(j)).max(mu0 / self.gap_lo(j, v[j]));
            }
            if self.has_hi[j] {
                z_hi[j] = w(j).max(mu0 / self.gap_hi(j, v[j]));
            }
        }
    }
    /// Over the bounded sides: the largest |gap * z - mu|, the sum of |z| and the number of
    /// sides (the complementarity part of the KKT error and of its scaling s_c).
    pub fn complementarity_error(&self, v: &[f64], z_lo: &[f64], z_hi: &[f64], mu: f64) -> (f64, f64, usize) {
        let (mut err, mut z1, mut count) = (0.0f64, 0.0f64, 0usize);
        for j in 0..v.len() {
            if self.has_lo[j] {
                err = err.max((self.gap_lo(j, v[j]) * z_lo[j] - mu).abs());
                z1 += z_lo[j].abs();
                count += 1;
            }
            if self.has_hi[j] {
                err = err.max((self.gap_hi(j, v[j]) * z_hi[j] - mu).abs());
                z1 += z_hi[j].abs();
                count += 1;
            }
        }
        (err, z1, count)
    }
    /// Every bounded side's multiplier set to `value`.
    pub fn fill_multipliers(&self, value: f64, z_lo: &mut [f64], z_hi: &mut [f64]) {
        for j in 0..self.lo.len() {
            if self.has_lo[j] {
                z_lo[j] = value;
            }
            if self.has_hi[j] {
                z_hi[j] = value;
            }
        }
    }
    /// g plus the derivative of the barrier terms -mu ln(v - lo) - mu ln(hi - v) with
    /// respect to v (added term by term, so the rounding is that of the inline sums).
    pub fn add_barrier_grad(&self, j: usize, v: f64, mu: f64, g: f64) -> f64 {
        self.add_target_grad(j, v, mu, mu, g)
    }
    /// The same with a complementarity target per side (t = mu: the barrier gradient; the
    /// predictor's 0 or the corrector's mu - dg dz otherwise).
    pub fn add_target_grad(&self, j: usize, v: f64, t_lo: f64, t_hi: f64, mut g: f64) -> f64 {
        if self.has_lo[j] {
            g -= t_lo / self.gap_lo(j, v);
        }
        if self.has_hi[j] {
            g += t_hi / self.gap_hi(j, v);
        }
        g
    }
    /// Sum and smallest of gap * z over the bounded sides at `at` after the step (alpha_p dv,
    /// alpha_d dz) along `d`, and the number of sides.
    pub fn complementarity_after(&self, at: Values, d: Values, alpha_p: f64, alpha_d: f64) -> (f64, f64, usize) {
        let (v, z_lo, z_hi) = (at.v, at.z_lo, at.z_hi);
        let (dv, dz_lo, dz_hi) = (d.v, d.z_lo, d.z_hi);
        let (mut sum, mut min, mut count) = (0.0, f64::INFINITY, 0);
        for j in 0..v.len() {
            if self.has_lo[j] {
                let w = (self.gap_lo(j, v[j]) + alpha_p * dv[j]) * (z_lo[j] + alpha_d * dz_lo[j]);
                sum += w;
                min = min.min(w);
                count += 1;
            }
            if self.has_hi[j] {
                let w = (self.gap_hi(j, v[j]) - alpha_p * dv[j]) * (z_hi[j] + alpha_d * dz_hi[j]);
                sum += w;
                min = min.min(w);
                count += 1;
            }
        }
        (sum, min, count)
    }
    /// The primal-dual barrier Hessian z_lo / (v - lo) + z_hi / (hi - v).
    pub fn sigma(&self, j: usize, v: f64, z_lo: f64, z_hi: f64) -> f64 {
        let mut s = 0.0;
        if self.has_lo[j] {
            s += z_lo / self.gap_lo(j, v);
        }
        if self.has_hi[j] {
            s += z_hi / self.gap_hi(j, v);
        }
        s
    }
}

/// Largest step in (0, 1] that keeps every bounded v at least the fraction 1 - tau of its
/// distance to the bound (eq. 15).
pub(super) fn fraction_to_boundary(
    tau: f64,
    v: &[f64],
    dv: &[f64],
    lo: &[f64],
    hi: &[f64],
    has_lo: &[bool],
    has_hi: &[bool],
) -> f64 {
    let mut a = 1.0f64;
    for j in 0..v.len() {
        if has_lo[j] && dv[j] < 0.0 {
            a = a.min(-tau * (v[j] - lo[j]) / dv[j]);
        }
        if has_hi[j] && dv[j] > 0.0 {
            a = a.min(tau * (hi[j] - v[j]) / dv[j]);
        }
    }
    a
}

/// The same for multipliers, which must stay positive (eq. 16).
pub(super) fn mult_fraction(tau: f64, z: &[f64], dz: &[f64], has: &[bool]) -> f64 {
    let mut a = 1.0f64;
    for j in 0..z.len() {
        if has[j] && dz[j] < 0.0 {
            a = a.min(-tau * z[j] / dz[j]);
        }
    }
    a
}
