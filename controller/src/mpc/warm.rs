//! Warm start of a step's OCPs from a plan of the previous step: the plan shifted by the time
//! since that step and mapped onto the phases of the new region sequence. A phase whose region
//! the shifted plan passes through takes that part of it (the junctions where the plan enters
//! the next region of the sequence); a sequence the plan leaves, or outlives, is extended
//! through the centroids of its remaining regions, and a plan that stays in the terminal
//! region to its end is extended straight ahead towards the previous horizon.
//!
//! The mapping needs only the plan's x, y (state components 0, 1) and heading (2), which every
//! formulation's model shares; the other components are carried along or held.

use crate::ocp::{Guess, Plan};
use crate::perception::{Region, P2};

/// Distance [m] outside a region's rows that still counts as inside (the start region's rows
/// are relaxed for the vehicle on its boundary, and the plan's nodes sit on the junctions).
const INSIDE_TOL: f64 = 0.1;

/// A warm-start guess and how much of it the previous plan gave.
#[derive(Clone, Debug, PartialEq)]
pub struct Mapped {
    pub guess: Guess,
    /// Phases of the new sequence the shifted plan passes through (from the first).
    pub matched: usize,
    /// Seconds of the guess taken from the shifted plan (the rest is extension).
    pub from_plan: f64,
}

/// One point of a trajectory.
#[derive(Clone, Debug)]
struct Pt {
    t: f64,
    x: Vec<f64>,
    u: Vec<f64>,
}

fn lerp(a: &Pt, b: &Pt, t: f64) -> Pt {
    let s = if b.t > a.t { ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0) } else { 1.0 };
    let mix = |p: &[f64], q: &[f64]| p.iter().zip(q).map(|(p, q)| p + s * (q - p)).collect();
    Pt { t, x: mix(&a.x, &b.x), u: mix(&a.u, &b.u) }
}

fn inside(r: &Region, x: &[f64]) -> bool {
    r.violation(P2::new(x[0], x[1])) <= INSIDE_TOL
}

/// The first time in [a.t, b.t] where `pred` holds on the segment a -> b, given it holds at b.
fn first_where(a: &Pt, b: &Pt, pred: impl Fn(&[f64]) -> bool) -> Pt {
    let (mut lo, mut hi) = (a.t, b.t);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if pred(&lerp(a, b, mid).x) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lerp(a, b, hi)
}

/// The points of `plan` after `shift` [s], their times measured from `shift`, the first at
/// exactly `shift` with the state `x0` (the new OCP's initial state).
fn shifted(plan: &Plan, shift: f64, x0: &[f64]) -> Vec<Pt> {
    let mut all: Vec<Pt> = Vec::new();
    for ph in &plan.phases {
        for ((t, x), u) in ph.t.iter().zip(&ph.x).zip(&ph.u) {
            // Phase junctions repeat a time: keep the first point.
            if all.last().is_none_or(|p| *t > p.t + 1e-9) {
                all.push(Pt { t: *t, x: x.clone(), u: u.clone() });
            }
        }
    }
    let Some(k) = all.iter().position(|p| p.t > shift) else { return Vec::new() };
    let mut first = if k == 0 { all[0].clone() } else { lerp(&all[k - 1], &all[k], shift) };
    first.t = shift;
    let k0 = x0.len().min(first.x.len());
    first.x[..k0].copy_from_slice(&x0[..k0]);
    std::iter::once(first).chain(all.into_iter().skip(k)).map(|p| Pt { t: p.t - shift, ..p }).collect()
}

/// The guess for the OCP over `regions` (start region first) from state `x0`: `plan` (solved
/// at a step `shift` seconds ago) shifted and mapped onto the phases, the horizon within
/// `horizon` = (T_p,min, T_p,max) and no phase shorter than `min_phase` [s]. `None` when
/// nothing of the plan is left after the shift.
pub fn map_plan(
    plan: &Plan,
    shift: f64,
    x0: &[f64],
    regions: &[&Region],
    horizon: (f64, f64),
    min_phase: f64,
) -> Option<Mapped> {
    let n = regions.len();
    let pts = shifted(plan, shift, x0);
    if n == 0 || pts.len() < 2 || x0.len() < 3 {
        return None;
    }
    // Walk the shifted plan: a junction where it enters the next region of the sequence; the
    // mapped part ends where it leaves the present phase's region otherwise.
    let mut traj = vec![pts[0].clone()];
    let mut junctions: Vec<f64> = Vec::new();
    let mut k = 0;
    let mut left = false;
    'walk: for i in 1..pts.len() {
        let (a, b) = (traj.last().cloned().unwrap_or_else(|| pts[i - 1].clone()), &pts[i]);
        let mut a = a;
        while k + 1 < n && inside(regions[k + 1], &b.x) {
            let j = first_where(&a, b, |x| inside(regions[k + 1], x));
            junctions.push(j.t);
            traj.push(j.clone());
            a = j;
            k += 1;
        }
        if !inside(regions[k], &b.x) {
            let e = first_where(&a, b, |x| !inside(regions[k], x));
            if e.t > a.t {
                traj.push(e);
            }
            left = true;
            break 'walk;
        }
        traj.push(b.clone());
    }
    let matched = k + 1;
    let from_plan = traj.last().map_or(0.0, |p| p.t);
    let last = traj.last().cloned()?;
    // Speed over ground at the end of the mapped part (at least 1 m/s).
    let prev = &traj[traj.len().saturating_sub(2)];
    let dt = last.t - prev.t;
    let (vx, vy) = if dt > 1e-6 { ((last.x[0] - prev.x[0]) / dt, (last.x[1] - prev.x[1]) / dt) } else { (0.0, 0.0) };
    let speed = {
        let length: f64 = traj.windows(2).map(|w| (w[1].x[0] - w[0].x[0]).hypot(w[1].x[1] - w[0].x[1])).sum();
        let v = vx.hypot(vy);
        if v > 1.0 {
            v
        } else if from_plan > 0.0 {
            (length / from_plan).max(1.0)
        } else {
            1.0
        }
    };
    let zero_u = vec![0.0; last.u.len()];
    let goal = plan.horizon().clamp(horizon.0, horizon.1);
    if matched < n {
        // The sequence goes on where the plan does not: through the remaining centroids.
        let mut from = last.clone();
        junctions.push(from.t);
        for (j, r) in regions.iter().enumerate().skip(matched) {
            let c = r.centroid();
            let d = (c.x - from.x[0]).hypot(c.y - from.x[1]);
            let mut x = from.x.clone();
            (x[0], x[1]) = (c.x, c.y);
            let psi = (c.y - from.x[1]).atan2(c.x - from.x[0]);
            x[2] = from.x[2] + (psi - from.x[2]).sin().atan2((psi - from.x[2]).cos());
            let p = Pt { t: from.t + (d / speed).max(min_phase), x, u: zero_u.clone() };
            if j + 1 < n {
                junctions.push(p.t);
            }
            traj.push(p.clone());
            from = p;
        }
    } else if !left && last.t < goal {
        // The plan stays in the terminal region to its end: on straight ahead, within it.
        let ahead = |s: f64| {
            let mut x = last.x.clone();
            x[0] += vx * s;
            x[1] += vy * s;
            Pt { t: last.t + s, x, u: zero_u.clone() }
        };
        let mut end = ahead(goal - last.t);
        if vx.hypot(vy) <= 1.0 {
            end = ahead(0.0);
        } else if !inside(regions[n - 1], &end.x) {
            end = first_where(&ahead(0.0), &end, |x| !inside(regions[n - 1], x));
        }
        if end.t > last.t + 1e-6 {
            traj.push(end);
        }
    }
    Some(Mapped { guess: rescale(&traj, &junctions, n, horizon, min_phase), matched, from_plan })
}

/// The trajectory as a [`Guess::Trajectory`] with `n` phases split at `junctions`: each phase
/// at least `min_phase` long (its points spread over that time) and the horizon within
/// `horizon`.
fn rescale(traj: &[Pt], junctions: &[f64], n: usize, horizon: (f64, f64), min_phase: f64) -> Guess {
    let end = traj.last().map_or(0.0, |p| p.t);
    let mut edges = vec![0.0];
    edges.extend(junctions.iter().copied().take(n - 1));
    while edges.len() < n {
        // Fewer junctions than phases cannot happen by construction; split the last part.
        let a = *edges.last().unwrap_or(&0.0);
        edges.push(a + 0.5 * (end - a));
    }
    edges.push(end);
    let raw: Vec<f64> = edges.windows(2).map(|w| w[1] - w[0]).collect();
    let mut durations: Vec<f64> = raw.iter().map(|d| d.max(min_phase)).collect();
    let total: f64 = durations.iter().sum();
    let scale = if total > horizon.1 {
        horizon.1 / total
    } else if total < horizon.0 {
        horizon.0 / total
    } else {
        1.0
    };
    for d in durations.iter_mut() {
        *d = (*d * scale).max(min_phase);
    }
    // Each phase's points mapped affinely from [edges_j, edges_j+1] onto its new interval.
    let (mut t, mut x, mut u) = (Vec::new(), Vec::new(), Vec::new());
    let mut start = 0.0;
    for j in 0..n {
        let (a, b) = (edges[j], edges[j + 1]);
        for p in traj.iter().filter(|p| p.t >= a - 1e-12 && p.t <= b + 1e-12) {
            let s = if b > a { (p.t - a) / (b - a) } else { 0.0 };
            let tn = start + s * durations[j];
            if t.last().is_none_or(|&l: &f64| tn > l + 1e-12) {
                t.push(tn);
                x.push(p.x.clone());
                u.push(p.u.clone());
            }
        }
        start += durations[j];
    }
    Guess::Trajectory { t, x, u, durations }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ocp::PhasePlan;
    use crate::perception::EdgeKind;

    fn rect(i: usize, x0: f64, x1: f64, y0: f64, y1: f64) -> Region {
        let v = vec![P2::new(x0, y0), P2::new(x1, y0), P2::new(x1, y1), P2::new(x0, y1)];
        Region::new(i, v, vec![EdgeKind::Obstacle; 4], None)
    }

    /// A straight run along y = 0 at 10 m/s over `t1` s in one phase, sampled every 0.1 s.
    fn straight(t1: f64) -> Plan {
        let k = (t1 / 0.1).round() as usize;
        let t: Vec<f64> = (0..=k).map(|i| i as f64 * 0.1).collect();
        let x = t.iter().map(|&t| vec![10.0 * t, 0.0, 0.0, 0.0]).collect();
        let u = t.iter().map(|_| vec![0.0]).collect();
        Plan { phases: vec![PhasePlan { t: t.clone(), x, u, duration: t1 }] }
    }

    fn sample(g: &Guess, at: f64) -> Vec<f64> {
        let Guess::Trajectory { t, x, .. } = g else { panic!("a trajectory guess") };
        let i = t.iter().position(|&s| s >= at - 1e-9).unwrap_or(t.len() - 1);
        if i == 0 || (t[i] - at).abs() < 1e-9 {
            return x[i].clone();
        }
        let s = (at - t[i - 1]) / (t[i] - t[i - 1]);
        x[i - 1].iter().zip(&x[i]).map(|(a, b)| a + s * (b - a)).collect()
    }

    /// The previous plan drives 40 m in one region; the new step, 0.5 s (5 m) later, sees
    /// that stretch as two regions split at x = 20 m. The shifted plan must start at the new
    /// state, the junction must be where the plan crosses x = 20 m (1.5 s after the shift), and
    /// the second phase must run to the plan's end and then straight on to the previous
    /// horizon (4 s), inside the terminal region.
    #[test]
    fn a_shifted_plan_maps_onto_the_new_sequence_at_the_region_crossing() {
        let plan = straight(4.0);
        let regions = [rect(0, -5.0, 20.0, -3.0, 3.0), rect(1, 20.0, 60.0, -3.0, 3.0)];
        let refs: Vec<&Region> = regions.iter().collect();
        let x0 = [5.0, 0.2, 0.0, 0.0];
        let m = map_plan(&plan, 0.5, &x0, &refs, (1.0, 10.0), 0.05).expect("mapped");
        assert_eq!(m.matched, 2);
        assert!((m.from_plan - 3.5).abs() < 1e-9, "{}", m.from_plan);
        let d = m.guess.durations().to_vec();
        assert_eq!(d.len(), 2);
        // Region 1 counts from x = 19.9 m (the tolerance): 1.49 s after the shift.
        assert!((d[0] - 1.49).abs() < 1e-6, "junction at the crossing: {d:?}");
        assert!((d[0] + d[1] - 4.0).abs() < 1e-6, "extended to the previous horizon: {d:?}");
        assert_eq!(sample(&m.guess, 0.0)[..2], [5.0, 0.2]);
        assert!((sample(&m.guess, 1.49)[0] - 19.9).abs() < 1e-6);
        // 3.5 s of plan (to x = 40 m), then 0.5 s straight on at 10 m/s.
        assert!((sample(&m.guess, 4.0)[0] - 45.0).abs() < 1e-6);
    }

    /// A new sequence that turns off where the plan goes straight: the first phase keeps the
    /// plan up to where it leaves the start region, the second goes to the centroid of the
    /// region the plan never enters.
    #[test]
    fn a_sequence_the_plan_leaves_is_extended_through_its_centroids() {
        let plan = straight(4.0);
        let regions = [rect(0, -5.0, 20.0, -3.0, 3.0), rect(1, 15.0, 19.0, 3.0, 30.0)];
        let refs: Vec<&Region> = regions.iter().collect();
        let m = map_plan(&plan, 0.5, &[5.0, 0.0, 0.0, 0.0], &refs, (0.5, 10.0), 0.05).expect("mapped");
        assert_eq!(m.matched, 1);
        // Leaves the start region at x = 20.1 m (the tolerance): 1.51 s after the shift.
        assert!((m.from_plan - 1.51).abs() < 1e-6, "{}", m.from_plan);
        let d = m.guess.durations().to_vec();
        assert!((d[0] - 1.51).abs() < 1e-6, "{d:?}");
        let end = sample(&m.guess, d[0] + d[1]);
        assert!((end[0] - 17.0).abs() < 1e-6 && (end[1] - 16.5).abs() < 1e-6, "{end:?}");
        // Heading towards the centroid, up and back.
        let psi = (16.5f64).atan2(17.0 - 20.1);
        assert!((end[2] - psi).abs() < 1e-9, "{} vs {psi}", end[2]);
        // At 10 m/s over the 16.8 m to the centroid.
        let dist = (17.0f64 - 20.1).hypot(16.5);
        assert!((d[1] - dist / 10.0).abs() < 1e-6, "{d:?}");
    }

    #[test]
    fn nothing_is_left_of_a_plan_shorter_than_the_shift() {
        let plan = straight(0.4);
        let regions = [rect(0, -5.0, 20.0, -3.0, 3.0)];
        assert!(map_plan(&plan, 0.5, &[5.0, 0.0, 0.0, 0.0], &[&regions[0]], (0.5, 10.0), 0.05).is_none());
    }

    #[test]
    fn the_horizon_is_kept_within_its_bounds() {
        let plan = straight(4.0);
        let regions = [rect(0, -5.0, 100.0, -3.0, 3.0)];
        let m = map_plan(&plan, 0.5, &[5.0, 0.0, 0.0, 0.0], &[&regions[0]], (0.5, 2.0), 0.05).expect("mapped");
        let total: f64 = m.guess.durations().iter().sum();
        assert!((total - 2.0).abs() < 1e-9, "{total}");
    }
}
