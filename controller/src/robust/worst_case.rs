//! Algorithm 1 of Sec. 7.4.2, the worst-case search, and the corner check of Sec. 7.4.3.
//!
//! Algorithm 1 varies one parameter at a time over N_v values between its bounds (the others at
//! a reference scenario), runs every manoeuvre, and keeps the manoeuvres safe at all N_v values.
//! Over those it counts how often the metric is non-decreasing (N_in), non-increasing (N_de)
//! or neither (N_ot) in the parameter, with the largest metric range of each (R_in, R_de,
//! R_ot); the vote N R decides the worst bound (a smaller metric is worse: increasing means the
//! lower bound). The search repeats from the new worst scenario until it no longer changes.
//! Readings and choices: docs/results/robustness-worst-case.md.

use super::manoeuvres::{self, Manoeuvre, Metrics};
use super::{ParamSet, TABLE_7_1};
use crate::models::{VariableSpeed3Dof, VehicleParams};
use serde::{Deserialize, Serialize};

/// Which metric a search minimises (Sec. 7.4.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MetricKind {
    /// M_load, the smallest wheel load: the small-vertical-load type (S2).
    Load,
    /// M_traj, the trajectory's area: the "stiff" trajectory type (S1).
    Traj,
}

impl MetricKind {
    pub fn of(self, m: &Metrics) -> f64 {
        match self {
            MetricKind::Load => m.m_load,
            MetricKind::Traj => m.m_traj,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            MetricKind::Load => "load",
            MetricKind::Traj => "traj",
        }
    }
}

/// The settings of Algorithm 1.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchSettings {
    /// Values per parameter, N_v (the readings' choice: 5).
    pub nv: usize,
    /// Passes at most before giving up on convergence (the thesis converges in 2-3).
    pub max_passes: usize,
    /// Worker threads (the result does not depend on them).
    pub threads: usize,
}

impl Default for SearchSettings {
    fn default() -> Self {
        Self { nv: 5, max_passes: 8, threads: std::thread::available_parallelism().map_or(1, |n| n.get()) }
    }
}

/// The bound a parameter takes in a worst case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Bound {
    Lower,
    Upper,
}

/// What Algorithm 1 found for one parameter in one pass.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParamVotes {
    pub name: &'static str,
    /// Manoeuvres safe at all N_v values.
    pub n_safe: usize,
    pub n_in: usize,
    pub n_de: usize,
    pub n_ot: usize,
    pub r_in: f64,
    pub r_de: f64,
    pub r_ot: f64,
    /// Of the safe manoeuvres, those whose smallest metric is at the lower / upper bound.
    pub argmin_lower: usize,
    pub argmin_upper: usize,
    pub choice: Bound,
    /// The choice came from the votes (false: the non-monotonic vote won, and the bound that
    /// gives the smallest metric more often was taken, as the thesis does for L_f and P_d).
    pub by_vote: bool,
}

impl ParamVotes {
    /// The votes N R normalised to a largest of 1 (Fig. 7.7's last panel); zeros if none.
    pub fn normalised_votes(&self) -> [f64; 3] {
        let v = [self.n_in as f64 * self.r_in, self.n_de as f64 * self.r_de, self.n_ot as f64 * self.r_ot];
        let m = v.iter().copied().fold(0.0, f64::max);
        if m > 0.0 {
            v.map(|x| x / m)
        } else {
            [0.0; 3]
        }
    }
}

/// One pass of Algorithm 1 from a reference scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pass {
    pub reference: [f64; 12],
    pub votes: Vec<ParamVotes>,
    /// The worst scenario this pass assembled.
    pub worst: [f64; 12],
}

/// A converged (or stopped) search.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Search {
    pub kind: MetricKind,
    pub passes: Vec<Pass>,
    pub worst: [f64; 12],
    pub converged: bool,
}

/// `f(0..n)` on `threads` scoped threads, in index order (deterministic).
pub fn par_map<T: Send>(n: usize, threads: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let threads = threads.clamp(1, n.max(1));
    if threads == 1 {
        return (0..n).map(f).collect();
    }
    let chunk = n.div_ceil(threads);
    let f = &f;
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|t| s.spawn(move || (t * chunk..((t + 1) * chunk).min(n)).map(f).collect::<Vec<T>>()))
            .collect();
        // A worker's panic is a bug in `f`; re-raise it here rather than hide it.
        handles.into_iter().flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e))).collect()
    })
}

/// The factor bounds of parameter `i` (Table 7.1).
pub fn bounds(i: usize) -> (f64, f64) {
    (1.0 - TABLE_7_1[i].bound, 1.0 + TABLE_7_1[i].bound)
}

/// One pass of Algorithm 1: `eval(factors, j)` gives manoeuvre j's metric and safe flag
/// under the scenario `factors`; `n_manoeuvres` of them.
pub fn pass<F>(reference: &[f64; 12], n_manoeuvres: usize, eval: &F, s: &SearchSettings) -> Pass
where
    F: Fn(&[f64; 12], usize) -> (f64, bool) + Sync,
{
    let nv = s.nv.max(2);
    let mut votes = Vec::with_capacity(12);
    let mut worst = *reference;
    for i in 0..12 {
        let (lo, hi) = bounds(i);
        // Ascending values (readings: the printed linspace(v_max, v_min) contradicts the rule).
        let seq: Vec<f64> = (0..nv).map(|k| lo + (hi - lo) * k as f64 / (nv - 1) as f64).collect();
        let rows = par_map(n_manoeuvres, s.threads, |j| {
            let mut set = *reference;
            seq.iter()
                .map(|&v| {
                    set[i] = v;
                    eval(&set, j)
                })
                .collect::<Vec<(f64, bool)>>()
        });
        let mut v = ParamVotes {
            name: TABLE_7_1[i].name,
            n_safe: 0,
            n_in: 0,
            n_de: 0,
            n_ot: 0,
            r_in: 0.0,
            r_de: 0.0,
            r_ot: 0.0,
            argmin_lower: 0,
            argmin_upper: 0,
            choice: Bound::Lower,
            by_vote: true,
        };
        for row in rows.iter().filter(|r| r.iter().all(|&(_, safe)| safe)) {
            v.n_safe += 1;
            let m: Vec<f64> = row.iter().map(|&(m, _)| m).collect();
            let range =
                m.iter().copied().fold(f64::NEG_INFINITY, f64::max) - m.iter().copied().fold(f64::INFINITY, f64::min);
            if m.windows(2).all(|w| w[1] >= w[0]) {
                v.n_in += 1;
                v.r_in = v.r_in.max(range);
            } else if m.windows(2).all(|w| w[1] <= w[0]) {
                v.n_de += 1;
                v.r_de = v.r_de.max(range);
            } else {
                v.n_ot += 1;
                v.r_ot = v.r_ot.max(range);
            }
            let k_min = (0..nv).min_by(|&a, &b| m[a].total_cmp(&m[b])).unwrap_or(0);
            if k_min == 0 {
                v.argmin_lower += 1;
            } else if k_min == nv - 1 {
                v.argmin_upper += 1;
            }
        }
        let (vin, vde, vot) = (v.n_in as f64 * v.r_in, v.n_de as f64 * v.r_de, v.n_ot as f64 * v.r_ot);
        if vin.max(vde) >= vot {
            v.choice = if vin >= vde { Bound::Lower } else { Bound::Upper };
        } else {
            v.by_vote = false;
            v.choice = if v.argmin_lower >= v.argmin_upper { Bound::Lower } else { Bound::Upper };
        }
        worst[i] = match v.choice {
            Bound::Lower => lo,
            Bound::Upper => hi,
        };
        votes.push(v);
    }
    Pass { reference: *reference, votes, worst }
}

/// Algorithm 1 repeated from the nominal scenario, each pass from the previous pass's worst
/// scenario, until a pass returns its own reference (or `max_passes`).
pub fn search<F>(kind: MetricKind, n_manoeuvres: usize, eval: &F, s: &SearchSettings) -> Search
where
    F: Fn(&[f64; 12], usize) -> (f64, bool) + Sync,
{
    let mut reference = [1.0; 12];
    let mut passes = Vec::new();
    for _ in 0..s.max_passes.max(1) {
        let p = pass(&reference, n_manoeuvres, eval, s);
        let done = p.worst == reference;
        reference = p.worst;
        passes.push(p);
        if done {
            return Search { kind, passes, worst: reference, converged: true };
        }
    }
    Search { kind, passes, worst: reference, converged: false }
}

/// The evaluation of Sec. 7.4.2: the 3-DoF model of `base` under a scenario (its derived
/// quantities by [`ParamSet::prediction_params`]) on the manoeuvres.
pub struct ModelEval<'a> {
    pub base: &'a VehicleParams,
    pub manoeuvres: &'a [Manoeuvre],
}

impl ModelEval<'_> {
    /// The model of scenario `factors` (unchecked factors: Algorithm 1 stays within bounds).
    pub fn model(&self, factors: &[f64; 12]) -> VariableSpeed3Dof {
        VariableSpeed3Dof { params: ParamSet { factors: *factors }.prediction_params(self.base), ..Default::default() }
    }
    pub fn metrics(&self, factors: &[f64; 12], j: usize) -> Metrics {
        manoeuvres::metrics(&self.model(factors), &self.manoeuvres[j])
    }
}

/// The 2^12 corner scenarios of Sec. 7.4.3: bit i of `index` set means parameter i at its
/// upper bound.
pub const N_CORNERS: usize = 1 << 12;

pub fn corner(index: usize) -> [f64; 12] {
    std::array::from_fn(|i| {
        let (lo, hi) = bounds(i);
        if index >> i & 1 == 1 {
            hi
        } else {
            lo
        }
    })
}

/// The corner index of a scenario at the bounds (None if a factor is not at a bound).
pub fn corner_index(factors: &[f64; 12]) -> Option<usize> {
    let mut idx = 0;
    for (i, f) in factors.iter().enumerate() {
        let (lo, hi) = bounds(i);
        if (f - hi).abs() < 1e-9 {
            idx |= 1 << i;
        } else if (f - lo).abs() >= 1e-9 {
            return None;
        }
    }
    Some(idx)
}

/// One scenario on the lower envelope of the smallest wheel load over time.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnvelopeMember {
    pub corner: usize,
    /// Samples (of [`manoeuvres::STEP`]) at which it has the smallest load, and the first.
    pub samples: usize,
    pub first_time: f64,
    /// Its own M_load [N].
    pub m_load: f64,
}

/// The corner check of one manoeuvre.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CornerCheck {
    pub manoeuvre: Manoeuvre,
    /// The metrics of every corner, by index.
    pub metrics: Vec<Metrics>,
    /// The corner with the smallest M_traj and the one with the smallest M_load.
    pub stiffest: usize,
    pub smallest_load: usize,
    /// The scenarios that make up the lower envelope of the smallest wheel load over time, in
    /// the order they first lead it (Fig. 7.13).
    pub envelope: Vec<EnvelopeMember>,
}

impl CornerCheck {
    /// How many corners have a smaller metric than `factors` on this manoeuvre.
    pub fn rank(&self, eval: &ModelEval, factors: &[f64; 12], kind: MetricKind) -> usize {
        let m = kind.of(&manoeuvres::metrics(&eval.model(factors), &self.manoeuvre));
        self.metrics.iter().filter(|c| kind.of(c) < m).count()
    }
}

/// Run every corner on `m`.
pub fn corner_check(base: &VehicleParams, m: &Manoeuvre, threads: usize) -> CornerCheck {
    let ms = [*m];
    let eval = ModelEval { base, manoeuvres: &ms };
    let responses = par_map(N_CORNERS, threads, |c| manoeuvres::simulate(&eval.model(&corner(c)), m));
    let metrics: Vec<Metrics> = responses.iter().map(|r| r.metrics()).collect();
    let argmin = |f: &dyn Fn(&Metrics) -> f64| {
        (0..N_CORNERS).min_by(|&a, &b| f(&metrics[a]).total_cmp(&f(&metrics[b]))).unwrap_or(0)
    };
    let stiffest = argmin(&|x| x.m_traj);
    let smallest_load = argmin(&|x| x.m_load);
    let mut envelope: Vec<EnvelopeMember> = Vec::new();
    for t in 0..responses[0].min_fz.len() {
        let c = (0..N_CORNERS).min_by(|&a, &b| responses[a].min_fz[t].total_cmp(&responses[b].min_fz[t])).unwrap_or(0);
        match envelope.iter_mut().find(|e| e.corner == c) {
            Some(e) => e.samples += 1,
            None => envelope.push(EnvelopeMember {
                corner: c,
                samples: 1,
                first_time: t as f64 * manoeuvres::STEP,
                m_load: metrics[c].m_load,
            }),
        }
    }
    CornerCheck { manoeuvre: *m, metrics, stiffest, smallest_load, envelope }
}

/// The share of the horizon a scenario must lead the smallest-load envelope for to count as
/// a less likely worst case (our reading of "noticeably different", Sec. 7.4.3).
pub const ENVELOPE_SHARE: f64 = 0.1;

/// The less likely smallest-load worst cases of Sec. 7.4.3: on each of `checks`, the corners
/// of the smallest-load envelope other than `s2` whose own M_load is below S2's on that
/// manoeuvre (the thesis's definition of a less likely worst case) and that lead the envelope
/// for at least `min_share` of the samples. By check, then by when they first lead; each once.
/// Returns (check index, member).
pub fn less_likely_load(
    checks: &[CornerCheck],
    s2: &[f64; 12],
    base: &VehicleParams,
    min_share: f64,
) -> Vec<(usize, EnvelopeMember)> {
    let mut out: Vec<(usize, EnvelopeMember)> = Vec::new();
    let s2_corner = corner_index(s2);
    for (k, ch) in checks.iter().enumerate() {
        let model = ModelEval { base, manoeuvres: &[] }.model(s2);
        let s2_load = manoeuvres::metrics(&model, &ch.manoeuvre).m_load;
        let samples: usize = ch.envelope.iter().map(|e| e.samples).sum();
        for e in &ch.envelope {
            let noticeable = e.samples as f64 >= min_share * samples as f64;
            if Some(e.corner) != s2_corner
                && e.m_load < s2_load
                && noticeable
                && !out.iter().any(|(_, o)| o.corner == e.corner)
            {
                out.push((k, e.clone()));
            }
        }
    }
    out
}

/// A named scenario as the study writes it (`scenarios.json`): `factors` as [`ParamSet`] reads them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NamedSet {
    pub name: String,
    /// How it was found.
    pub source: String,
    #[serde(flatten)]
    pub set: ParamSet,
}

/// Read a `scenarios.json` written by `agv study worst-case`, each set checked against Table 7.1.
pub fn read_scenarios(text: &str) -> anyhow::Result<Vec<NamedSet>> {
    use anyhow::Context;
    let sets: Vec<NamedSet> = serde_json::from_str(text).context("not a list of named parameter sets")?;
    for s in &sets {
        ParamSet::new(s.set.factors).with_context(|| format!("scenario {}", s.name))?;
    }
    Ok(sets)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lo(i: usize) -> f64 {
        bounds(i).0
    }
    fn hi(i: usize) -> f64 {
        bounds(i).1
    }

    /// A synthetic metric over 40 "manoeuvres" whose worst corner is known: increasing in
    /// parameters 0-5 (worst low), decreasing in 6-10 (worst high) and, in parameter 11, a
    /// bump that is non-monotonic for every manoeuvre yet lowest at the upper bound in most.
    /// Parameter 3's slope flips sign with the reference value of parameter 0, an
    /// interaction only a second pass sees. Manoeuvres j >= 35 are unsafe at parameter 1's upper bound.
    fn synthetic(f: &[f64; 12], j: usize) -> (f64, bool) {
        let w = 1.0 + j as f64 / 40.0;
        let mut m = 100.0;
        for (i, fi) in f.iter().enumerate().take(6) {
            m += w * (i + 1) as f64 * fi;
        }
        for (i, fi) in f.iter().enumerate().take(11).skip(6) {
            m -= w * (i - 5) as f64 * fi;
        }
        // Parameter 3: slope 4 w (above) plus an interaction 8 w (f0 - 0.95) / 0.05 f3, so the
        // slope is +12 w at f0 = 1 and -4 w at f0 = 0.9: the worst L_f flips once M_s is at
        // its lower bound.
        m += 8.0 * w * (f[0] - 0.95) / 0.05 * f[3];
        // Parameter 11: a bump with its top at 0.9 (inside [0.7, 1.3]); the upper end lower for
        // 30 of the 40 manoeuvres.
        let c = if j < 30 { 0.9 } else { 1.1 };
        m += -10.0 * (f[11] - c).powi(2) * w;
        let safe = !(j >= 35 && f[1] > 1.07);
        (m, safe)
    }

    #[test]
    fn algorithm_1_finds_the_known_worst_corner_of_a_synthetic_metric() {
        let s = SearchSettings { threads: 2, ..Default::default() };
        let r = search(MetricKind::Load, 40, &synthetic, &s);
        assert!(r.converged, "{} passes", r.passes.len());
        let mut want = [0.0; 12];
        for (i, w) in want.iter_mut().enumerate() {
            *w = if i < 6 { lo(i) } else { hi(i) };
        }
        // Pass 1 (from nominal) takes L_f low; with M_s low the interaction flips it high.
        assert_eq!(r.passes[0].worst[3], lo(3));
        want[3] = hi(3);
        assert_eq!(r.worst, want, "passes {:?}", r.passes.iter().map(|p| p.worst).collect::<Vec<_>>());
        assert!(r.passes.len() >= 3, "a second pass changes L_f and a third confirms");
        let last = r.passes.last().unwrap();
        // Parameter 1's unsafe manoeuvres are left out; the others count every manoeuvre.
        assert_eq!(last.votes[1].n_safe, 35);
        assert_eq!(last.votes[0].n_safe, 40);
        assert_eq!(last.votes[0].n_in, 40);
        assert_eq!(last.votes[7].n_de, 40);
        // Parameter 11: non-monotonic everywhere, resolved by where the minimum lies.
        let v11 = &last.votes[11];
        assert_eq!((v11.n_ot, v11.by_vote), (40, false));
        assert_eq!((v11.argmin_upper, v11.argmin_lower), (30, 10));
        assert_eq!(v11.normalised_votes(), [0.0, 0.0, 1.0]);
        // Deterministic and independent of the thread count.
        let one = search(MetricKind::Load, 40, &synthetic, &SearchSettings { threads: 1, ..s.clone() });
        assert_eq!(one, r);
    }

    #[test]
    fn there_are_4096_corners_each_at_the_bounds() {
        assert_eq!(N_CORNERS, 4096);
        let mut seen = std::collections::HashSet::new();
        for c in 0..N_CORNERS {
            let f = corner(c);
            assert_eq!(corner_index(&f), Some(c));
            assert!(ParamSet::new(f).is_ok());
            seen.insert(f.map(f64::to_bits));
        }
        assert_eq!(seen.len(), 4096);
        assert_eq!(corner_index(&[1.0; 12]), None);
        for (_, f) in super::super::THESIS_WORST_CASES {
            assert!(corner_index(&f).is_some(), "the thesis's worst cases are corners");
        }
    }

    #[test]
    fn less_likely_cases_are_below_s2_and_lead_the_envelope_long_enough() {
        let base = VehicleParams::default();
        let m = manoeuvres::CHECK[2].1;
        let s2 = super::super::thesis_worst_case("S2").unwrap().factors;
        let s2_corner = corner_index(&s2).unwrap();
        let s2_load = manoeuvres::metrics(&ModelEval { base: &base, manoeuvres: &[] }.model(&s2), &m).m_load;
        let member = |corner, samples, m_load| EnvelopeMember { corner, samples, first_time: 0.0, m_load };
        let ch = CornerCheck {
            manoeuvre: m,
            metrics: Vec::new(),
            stiffest: 0,
            smallest_load: 0,
            envelope: vec![
                member(s2_corner, 100, s2_load), // S2 itself: never
                member(7, 50, s2_load - 100.0),  // below S2, half the horizon: kept
                member(8, 5, s2_load - 500.0),   // below S2 but only 5 of 201 samples
                member(9, 46, s2_load + 1.0),    // leads long but its minimum is above S2's
            ],
        };
        let got = less_likely_load(&[ch.clone(), ch], &s2, &base, ENVELOPE_SHARE);
        assert_eq!(got.len(), 1, "one corner, counted once over both checks");
        assert_eq!((got[0].0, got[0].1.corner), (0, 7));
    }

    fn thesis_corner(name: &str) -> usize {
        corner_index(&super::super::thesis_worst_case(name).unwrap().factors).unwrap()
    }

    #[test]
    fn the_corner_check_on_the_thesis_model_finds_its_worst_cases() {
        // The thesis's 3-DoF model (Table 6.1's K's) on A, B, C of Sec. 7.4.3.
        let base = VehicleParams::default();
        let checks: Vec<CornerCheck> = manoeuvres::CHECK.iter().map(|(_, m)| corner_check(&base, m, 2)).collect();
        // Accelerating (A): S1 and S2 are the actual worst cases of all 4096.
        assert_eq!(checks[0].stiffest, thesis_corner("S1"));
        assert_eq!(checks[0].smallest_load, thesis_corner("S2"));
        // Decelerating, the lower h_CG is stiffer: S3 (Table 7.4).
        assert_eq!(checks[1].stiffest, thesis_corner("S3"));
        assert_eq!(checks[2].stiffest, thesis_corner("S3"));
        // Hard deceleration (C): the smallest load is S6's, and S5 and S6 are less likely
        // worst cases by the envelope rule (the thesis's S4 differs from ours in M_s only).
        assert_eq!(checks[2].smallest_load, thesis_corner("S6"));
        let s2 = super::super::thesis_worst_case("S2").unwrap().factors;
        let less: Vec<usize> =
            less_likely_load(&checks[1..], &s2, &base, ENVELOPE_SHARE).iter().map(|(_, e)| e.corner).collect();
        assert!(less.contains(&thesis_corner("S5")) && less.contains(&thesis_corner("S6")), "{less:?}");
        assert!(less.contains(&(thesis_corner("S4") & !1)), "S4 with M_s low: {less:?}");
    }

    /// Algorithm 1 on every 10th of the 3021 manoeuvres of Table 7.2, a CI-sized share (`agv
    /// study worst-case` runs all of them, about 5 min on two cores, with the same result:
    /// docs/results/robustness-worst-case.md).
    #[test]
    fn algorithm_1_on_table_7_2_finds_the_thesiss_s1_and_s2() {
        let base = VehicleParams::default();
        let ms: Vec<_> = manoeuvres::table_7_2().into_iter().step_by(10).collect();
        let eval = ModelEval { base: &base, manoeuvres: &ms };
        let s = SearchSettings::default();
        for (kind, name) in [(MetricKind::Traj, "S1"), (MetricKind::Load, "S2")] {
            let f = |set: &[f64; 12], j: usize| {
                let m = eval.metrics(set, j);
                (kind.of(&m), m.safe)
            };
            let r = search(kind, ms.len(), &f, &s);
            assert!(r.converged);
            assert_eq!(r.worst, super::super::thesis_worst_case(name).unwrap().factors, "{name}");
        }
    }

    #[test]
    fn par_map_keeps_the_order() {
        assert_eq!(par_map(10, 3, |i| i * i), (0..10).map(|i| i * i).collect::<Vec<_>>());
        assert_eq!(par_map(0, 4, |i| i), Vec::<usize>::new());
    }

    #[test]
    fn named_sets_round_trip_and_bad_factors_are_refused() {
        let sets = vec![NamedSet { name: "S2".into(), source: "test".into(), set: ParamSet { factors: corner(5) } }];
        let text = serde_json::to_string(&sets).unwrap();
        assert_eq!(read_scenarios(&text).unwrap(), sets);
        let bad = text.replace("0.9,", "0.5,");
        assert!(read_scenarios(&bad).is_err());
    }
}
