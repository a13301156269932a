//! What a failed closed-loop run shows about its failure, read from the run itself: the
//! event (first contact, least clearance, least wheel load, closest approach to the target,
//! or the end of a time-out), the MPC's fall-back steps in the seconds before it, the
//! steering there, and one question for the full-knowledge oracle (is there a way that keeps
//! the planning margin?). From those, one mechanism per failure, so every failure of a
//! random-field study comes with the reason the run gives for it (docs/random-fields.md).

use crate::mpc::StepPlan;
use crate::oracle::{self, OracleResult, OracleSettings, Verdict};
use crate::scenario::Scenario;
use crate::sim::closed_loop::{Outcome, Sample};
use serde::{Deserialize, Serialize};

/// The MPC steps looked at before the event [s]: five steps of Ch. 5 at T_e = 0.5 s.
pub const WINDOW: f64 = 2.5;
/// Fall-back steps in the window from which the event counts as one of the fall-back's. A
/// fall-back step is any step whose plan does not keep the full margin: a plan with a reduced
/// l_SM (through a seen opening, or after every OCP was infeasible with l_SM), a
/// least-violation plan, or the rest of the previous plan.
pub const FALLBACK_STEPS: usize = 2;
/// Steering counts as at its limit from this fraction of the controller's bound.
pub const AT_LIMIT: f64 = 0.98;

/// Why a run failed, from the run (see [`account`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mechanism {
    /// Contact or soft contact after two or more steps in which no OCP solved with any
    /// margin, so the truck ran out the rest of an old plan; no way through the field keeps
    /// the planning margin.
    OldPlanNoMarginPath,
    /// The same, but a way keeping the planning margin existed.
    OldPlanMarginPathExisted,
    /// Contact or soft contact after two or more fall-back steps, the last with a new plan of
    /// reduced margin; no way keeps the planning margin: the ways there are narrower than
    /// the controller plans with, and it entered one with less.
    ReducedMarginNoMarginPath,
    /// The same, but a way keeping the planning margin existed: it chose a gap its margin
    /// did not fit.
    ReducedMarginMarginPathExisted,
    /// A lift-off after two or more fall-back steps.
    FallbackLiftOff,
    /// Fewer than two fall-back steps before the event: it happened on plans that had
    /// their margins, so the plant left what the plans predicted.
    OnPlan,
    /// Task incomplete: the truck passed the target outside its box.
    MissedTarget,
    /// Time-out standing still (below 0.5 m/s at the end).
    StoodStill,
    /// Time-out while moving.
    TooSlow,
}

impl Mechanism {
    pub fn label(self) -> &'static str {
        match self {
            Self::OldPlanNoMarginPath => "ran out an old plan, no OCP solved; no way keeps the planning margin",
            Self::OldPlanMarginPathExisted => {
                "ran out an old plan, no OCP solved; a way keeping the planning margin existed"
            }
            Self::ReducedMarginNoMarginPath => "on reduced-margin plans; no way keeps the planning margin",
            Self::ReducedMarginMarginPathExisted => {
                "on reduced-margin plans; a way keeping the planning margin existed"
            }
            Self::FallbackLiftOff => "lift-off on reduced-margin or fall-back plans",
            Self::OnPlan => "on plans with their margins (the plant left the prediction)",
            Self::MissedTarget => "passed the target outside its box",
            Self::StoodStill => "stood still until the time ran out",
            Self::TooSlow => "still moving when the time ran out",
        }
    }

    pub const ALL: [Mechanism; 9] = [
        Self::OldPlanNoMarginPath,
        Self::OldPlanMarginPathExisted,
        Self::ReducedMarginNoMarginPath,
        Self::ReducedMarginMarginPathExisted,
        Self::FallbackLiftOff,
        Self::OnPlan,
        Self::MissedTarget,
        Self::StoodStill,
        Self::TooSlow,
    ];

    pub fn key(self) -> String {
        serde_json::to_value(self).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default()
    }
}

/// The evidence of one failure and its mechanism.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailureAccount {
    /// Time of the event [s] and the front centre there [m].
    pub t: f64,
    pub x: f64,
    pub y: f64,
    /// Plant speed [m/s] and steering angle [deg] at the event.
    pub speed: f64,
    pub steering_deg: f64,
    /// Whether the steering reached [`AT_LIMIT`] of the controller's bound in the second
    /// before the event.
    pub steering_at_limit: bool,
    /// MPC steps in the [`WINDOW`] before the event, and how many of them fell back.
    pub steps: usize,
    pub fallback_steps: usize,
    /// Of those: plans with a reduced margin, least-violation plans, the rest of the previous
    /// plan (or the steering held), and braking fall-backs.
    pub reduced_margin: usize,
    pub least_violation: usize,
    pub rest_of_plan: usize,
    pub braking: usize,
    /// The least l_SM of the reduced-margin plans in the window [m].
    #[serde(default)]
    pub least_margin: Option<f64>,
    /// Whether the plan in force at the event was an old one (no OCP solved at its step: the
    /// rest of the previous plan, the steering held, or a least-violation plan).
    #[serde(default)]
    pub old_plan_at_event: bool,
    /// With an old plan at the event: the step that began the unbroken run of old steps up to
    /// it [s].
    #[serde(default)]
    pub old_plans_from: Option<f64>,
    /// Constant-speed collisions (asked by the caller): the latest MPC step at or before the
    /// event from whose plant state the contact oracle still finds a way [s], and the kind of
    /// plan that step chose: where the truck was last not yet lost. A way out after
    /// `old_plans_from` means the truck could still escape when its OCPs stopped solving.
    #[serde(default)]
    pub last_escape: Option<f64>,
    #[serde(default)]
    pub last_escape_plan: Option<PlanKind>,
    /// The last MPC step at or before the event whose plan kept the full margin [s].
    pub last_full_plan: Option<f64>,
    /// Closest approach of the front centre to the target [m] (task incomplete).
    pub target_distance: Option<f64>,
    /// The oracle's answer for a way keeping the planning margin (l_SM less the body's
    /// half-width) between the body and every obstacle, asked for contact failures.
    pub margin_path: Option<Verdict>,
    pub mechanism: Mechanism,
}

/// What a step's plan was, read from its fall-back note.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlanKind {
    /// An OCP solved with the full l_SM.
    #[serde(rename = "full margin")]
    FullMargin,
    /// A new plan with a reduced l_SM.
    #[serde(rename = "reduced margin")]
    ReducedMargin,
    /// No OCP solved: the rest of the previous plan, the steering held, a least-violation
    /// plan (with or without braking).
    #[serde(rename = "old plan")]
    OldPlan,
}

impl PlanKind {
    pub fn of(p: &StepPlan) -> Self {
        match p.failsafe.as_deref() {
            None => Self::FullMargin,
            Some(f) if f.contains("plan with l_SM") => Self::ReducedMargin,
            Some(_) => Self::OldPlan,
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Self::FullMargin => "full margin",
            Self::ReducedMargin => "reduced margin",
            Self::OldPlan => "old plan",
        }
    }
}

/// The event's sample index of a failed run.
fn event_index(outcome: Outcome, samples: &[Sample], target: (f64, f64)) -> usize {
    let argmin = |f: &dyn Fn(&Sample) -> f64| {
        samples.iter().enumerate().min_by(|a, b| f(a.1).total_cmp(&f(b.1))).map(|(i, _)| i).unwrap_or(0)
    };
    match outcome {
        Outcome::Collision => samples.iter().position(|s| s.footprint_clearance <= 0.0).unwrap_or(samples.len() - 1),
        Outcome::SoftCollision => argmin(&|s| s.footprint_clearance),
        Outcome::WheelLiftOff | Outcome::SoftLiftOff => argmin(&|s| s.out.fz.iter().copied().fold(f64::MAX, f64::min)),
        Outcome::TaskIncomplete => argmin(&|s| (s.out.x - target.0).hypot(s.out.y - target.1)),
        Outcome::Timeout | Outcome::Success => samples.len() - 1,
    }
}

/// The account of a failed run (`None` for a success or a run without samples).
/// `margin_path` is the oracle's answer for a way that keeps the planning margin, asked by
/// the caller for contact failures; `steering_limit` the controller's bound [rad].
pub fn account(
    outcome: Outcome,
    samples: &[Sample],
    plans: &[StepPlan],
    steering_limit: Option<f64>,
    target: (f64, f64),
    margin_path: Option<Verdict>,
) -> Option<FailureAccount> {
    if outcome == Outcome::Success || samples.is_empty() {
        return None;
    }
    let i = event_index(outcome, samples, target);
    let e = &samples[i];
    let window: Vec<&StepPlan> = plans.iter().filter(|p| p.t <= e.t + 1e-9 && p.t > e.t - WINDOW - 1e-9).collect();
    let kind = |p: &StepPlan, pat: &str| p.failsafe.as_deref().is_some_and(|f| f.contains(pat));
    let count = |pat: &str| window.iter().filter(|p| kind(p, pat)).count();
    let fallback_steps = window.iter().filter(|p| PlanKind::of(p) != PlanKind::FullMargin).count();
    let steering_at_limit = steering_limit.is_some_and(|lim| {
        samples[..=i].iter().rev().take_while(|s| s.t >= e.t - 1.0).any(|s| s.steering.abs() >= AT_LIMIT * lim)
    });
    let old = |p: &StepPlan| PlanKind::of(p) == PlanKind::OldPlan;
    let old_steps = window.iter().filter(|p| old(p)).count();
    let old_plan_at_event = window.last().is_some_and(|p| old(p));
    let before: Vec<&StepPlan> = plans.iter().filter(|p| p.t <= e.t + 1e-9).collect();
    let old_plans_from =
        old_plan_at_event.then(|| before.iter().rev().take_while(|p| old(p)).last().map(|p| p.t)).flatten();
    let least_margin = window
        .iter()
        .filter_map(|p| p.failsafe.as_deref()?.split("plan with l_SM = ").nth(1)?.trim_end_matches(" m").parse().ok())
        .reduce(f64::min);
    let fell_back = fallback_steps >= FALLBACK_STEPS;
    let has_margin_path = margin_path == Some(Verdict::Path);
    let mechanism = match outcome {
        Outcome::Collision | Outcome::SoftCollision if fell_back => {
            match (old_plan_at_event && old_steps >= FALLBACK_STEPS, has_margin_path) {
                (true, false) => Mechanism::OldPlanNoMarginPath,
                (true, true) => Mechanism::OldPlanMarginPathExisted,
                (false, false) => Mechanism::ReducedMarginNoMarginPath,
                (false, true) => Mechanism::ReducedMarginMarginPathExisted,
            }
        }
        Outcome::WheelLiftOff | Outcome::SoftLiftOff if fell_back => Mechanism::FallbackLiftOff,
        Outcome::TaskIncomplete => Mechanism::MissedTarget,
        Outcome::Timeout if e.out.u.abs() < 0.5 => Mechanism::StoodStill,
        Outcome::Timeout => Mechanism::TooSlow,
        _ => Mechanism::OnPlan,
    };
    Some(FailureAccount {
        t: e.t,
        x: e.out.x,
        y: e.out.y,
        speed: e.out.u,
        steering_deg: e.steering.to_degrees(),
        steering_at_limit,
        steps: window.len(),
        fallback_steps,
        reduced_margin: count("plan with l_SM"),
        least_violation: count("least-violation"),
        rest_of_plan: window
            .iter()
            .filter(|p| kind(p, "rest of the previous plan") || kind(p, "steering held"))
            .count(),
        braking: count("braking"),
        least_margin,
        old_plan_at_event,
        old_plans_from,
        last_escape: None,
        last_escape_plan: None,
        last_full_plan: plans.iter().rev().find(|p| p.t <= e.t + 1e-9 && p.failsafe.is_none()).map(|p| p.t),
        target_distance: (outcome == Outcome::TaskIncomplete).then(|| (e.out.x - target.0).hypot(e.out.y - target.1)),
        margin_path,
        mechanism,
    })
}

/// The latest MPC step at or before `t_event` from whose plant state (the first sample at or
/// after the step) the oracle with `settings` still finds a way to the target, the kind of
/// plan that step chose, and the oracle's search: where the truck was last not yet lost.
/// Steps are tried latest first until one finds a way (`None`: none does).
pub fn last_escape(
    sc: &Scenario,
    settings: &OracleSettings,
    plans: &[StepPlan],
    samples: &[Sample],
    t_event: f64,
) -> Option<(f64, PlanKind, OracleResult)> {
    plans.iter().rev().filter(|p| p.t <= t_event + 1e-9).find_map(|p| {
        let q = samples.iter().find(|q| q.t >= p.t - 1e-9)?;
        let o = &q.out;
        let r = oracle::search_from(sc, settings, [o.x, o.y, o.psi, o.v, o.yaw_rate, q.steering]);
        (r.verdict == Verdict::Path).then(|| (p.t, PlanKind::of(p), r))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::plant::PlantOutputs;

    fn sample(t: f64, x: f64, clearance: f64, steering: f64) -> Sample {
        Sample {
            t,
            out: PlantOutputs { x, y: 10.0 * t, u: 10.0, fz: [5000.0; 4], ..Default::default() },
            steering,
            speed_ref: 10.0,
            drive_torque: 0.0,
            throttle: 0.0,
            brake: 0.0,
            clearance,
            footprint_clearance: clearance,
        }
    }

    fn plan(t: f64, failsafe: Option<&str>) -> StepPlan {
        StepPlan {
            t,
            path: Vec::new(),
            steering: Vec::new(),
            speed: Vec::new(),
            acceleration: Vec::new(),
            rear_loads: Vec::new(),
            handover: Vec::new(),
            horizon: 3.0,
            failsafe: failsafe.map(String::from),
        }
    }

    /// A collision at 5.0 s: clearance falls 1 m per second from 5 m. Plans every 0.5 s;
    /// `fallbacks` lists the step times that fell back.
    fn collision(fallbacks: &[(f64, &str)], margin: Option<Verdict>) -> FailureAccount {
        let samples: Vec<Sample> = (0..=60).map(|k| sample(0.1 * k as f64, 0.0, 5.0 - 0.1 * k as f64, 0.05)).collect();
        let plans: Vec<StepPlan> = (0..=12)
            .map(|k| {
                let t = 0.5 * k as f64;
                plan(t, fallbacks.iter().find(|(ft, _)| (ft - t).abs() < 1e-9).map(|(_, w)| *w))
            })
            .collect();
        account(Outcome::Collision, &samples, &plans, Some(0.05), (0.0, 100.0), margin).unwrap()
    }

    #[test]
    fn the_event_is_the_first_contact_and_the_window_counts_the_fall_backs_before_it() {
        let a = collision(
            &[
                (2.0, "every OCP infeasible with l_SM = 3.00 m: plan with l_SM = 1.40 m"),
                (3.5, "every OCP infeasible with l_SM = 3.00 m: plan with l_SM = 1.40 m"),
                (4.0, "no OCP solved: rest of the previous plan"),
                (4.5, "no OCP solved: rest of the previous plan, braking"),
                (5.5, "no OCP solved: rest of the previous plan"),
            ],
            Some(Verdict::NoPath),
        );
        assert!((a.t - 5.0).abs() < 1e-9, "{a:?}");
        // Steps 2.5..=5.0 s: six, of which 3.5, 4.0 and 4.5 fell back (2.0 is before, 5.5 after).
        assert_eq!((a.steps, a.fallback_steps, a.reduced_margin, a.rest_of_plan, a.braking), (6, 3, 1, 2, 1));
        assert_eq!(a.last_full_plan, Some(5.0));
        assert_eq!((a.least_margin, a.old_plan_at_event), (Some(1.4), false));
        assert!(a.steering_at_limit);
        // The step at 5.0 s planned anew with the full margin: not an old plan at the event.
        assert_eq!(a.mechanism, Mechanism::ReducedMarginNoMarginPath);
        let rest = "no OCP solved: rest of the previous plan";
        let b = collision(&[(4.0, rest), (4.5, rest), (5.0, rest)], Some(Verdict::Path));
        assert_eq!((b.old_plan_at_event, b.least_margin, b.old_plans_from), (true, None, Some(4.0)));
        assert_eq!(a.old_plans_from, None);
        let kinds: Vec<&str> =
            [None, Some("x: plan with l_SM = 1.40 m"), Some("no OCP solved: rest of the previous plan")]
                .iter()
                .map(|f| PlanKind::of(&plan(0.0, *f)).label())
                .collect();
        assert_eq!(kinds, ["full margin", "reduced margin", "old plan"]);
        assert_eq!(b.mechanism, Mechanism::OldPlanMarginPathExisted);
        let c = collision(
            &[(4.0, "every OCP infeasible with l_SM = 3.00 m: plan with l_SM = 1.20 m"), (4.5, rest), (5.0, rest)],
            None,
        );
        assert_eq!((c.least_margin, c.mechanism), (Some(1.2), Mechanism::OldPlanNoMarginPath));
        let d = collision(
            &[(4.5, rest), (5.0, "no opening with l_SM = 3.00 m, only hypothetical ones: plan with l_SM = 2.00 m")],
            Some(Verdict::Path),
        );
        assert_eq!((d.least_margin, d.mechanism), (Some(2.0), Mechanism::ReducedMarginMarginPathExisted));
    }

    #[test]
    fn one_fall_back_step_is_not_enough_to_blame_the_fall_back() {
        let a = collision(&[(4.5, "no OCP solved: rest of the previous plan")], Some(Verdict::NoPath));
        assert_eq!((a.fallback_steps, a.mechanism), (1, Mechanism::OnPlan));
    }

    #[test]
    fn a_task_incompletion_is_placed_at_the_closest_approach_and_a_success_has_no_account() {
        // The front centre at (3 - t, 10 t) passes the target (3, 30): of the 0.1 s samples
        // the closest is t = 3 s, at (0, 30), 3 m from it.
        let samples: Vec<Sample> = (0..=60).map(|k| sample(0.1 * k as f64, 3.0 - 0.1 * k as f64, 9.0, 0.0)).collect();
        let plans = vec![plan(0.0, None)];
        let a = account(Outcome::TaskIncomplete, &samples, &plans, Some(0.05), (3.0, 30.0), None).unwrap();
        assert!((a.t - 3.0).abs() < 1e-9 && (a.target_distance.unwrap() - 3.0).abs() < 1e-9, "{a:?}");
        assert_eq!(a.mechanism, Mechanism::MissedTarget);
        assert!(account(Outcome::Success, &samples, &plans, None, (3.0, 30.0), None).is_none());
    }
}
