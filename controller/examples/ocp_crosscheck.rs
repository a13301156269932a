//! Rust side of `scripts/ocp-crosscheck.sh`: solves the cross-check problems repeatedly and
//! writes, per problem, a JSON spec (model parameters, mesh with the LGR data, bounds, the
//! initial NLP point) plus our result and timings, from which the Python side rebuilds the
//! identical NLP in CasADi.
//!
//! Both our NLP solvers run every problem from the same initial point: the SQP (Clarabel QPs)
//! and the interior-point method; each result goes into the spec under `ours.<solver>`.
//!
//! Warm (MPC-like) specs, `*_warm`: the problem re-solved after its initial state moved, from
//! the interior point's primal-dual solution of the original problem (`x0`, `lam_g0`,
//! `lam_x0`, CasADi's sign convention: positive where an upper bound is active); our interior
//! point and IPOPT (warm_start_init_point) start from that same point.
//!
//! Usage: `ocp_crosscheck --out DIR [--repeats K] [--linsolver qdldl|faer|auto]`

#[path = "common/mod.rs"]
mod common;

use agv::nlp::{IpmSettings, IpmSolver, KktCache, MuStrategy, Nlp, SqpSettings, SqpSolver, WarmStart};
use agv::ocp::catalog::{self, Problem};
use agv::ocp::{OcpModel, Transcription};
use anyhow::{bail, Context, Result};
use serde::Serialize;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::time::Instant;

/// Our result of one solver: status, objective, violation, timings and the solution.
fn run_ours<P: Nlp>(
    tr: &P,
    start: &WarmStart,
    repeats: usize,
    solve: &dyn Fn(&P, &WarmStart) -> agv::nlp::NlpResult,
    name: &str,
    solver: &str,
) -> Result<Value> {
    let mut times = Vec::new();
    let mut result = None;
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        let r = solve(tr, start);
        times.push(t.elapsed().as_secs_f64() * 1e3);
        result = Some(r);
    }
    let Some(r) = result else { bail!("no solve") };
    let mut c = vec![0.0; tr.m()];
    tr.eval(&r.x, &mut c).ok();
    let (mut lo, mut hi) = (vec![0.0; tr.m()], vec![0.0; tr.m()]);
    tr.con_bounds(&mut lo, &mut hi);
    let viol = c.iter().zip(lo.iter().zip(&hi)).map(|(v, (l, h))| (l - v).max(v - h).max(0.0)).fold(0.0, f64::max);
    times.sort_by(|a, b| a.total_cmp(b));
    let median = times[times.len() / 2];
    eprintln!(
        "{solver} {name}: {:?} J={:.12e} viol={viol:.1e} iters={} median {median:.2} ms",
        r.status, r.objective, r.stats.iterations
    );
    Ok(json!({
        "status": format!("{:?}", r.status),
        "objective": r.objective,
        "max_violation": viol,
        "iterations": r.stats.iterations,
        "times_ms": times,
        "median_ms": median,
        "x": r.x,
    }))
}

fn spec<M: OcpModel + Serialize>(
    kind: &str,
    p: Problem<M>,
    repeats: usize,
    sqp: &SqpSettings,
    ipm: &IpmSettings,
) -> Result<Value> {
    let name = p.name.clone();
    let guess = p.guess.clone();
    let tr = Transcription::new(p.ocp).with_context(|| format!("transcribing {name}"))?;
    let x0 = tr.initial_point(&guess).with_context(|| format!("guess for {name}"))?;
    let start = WarmStart { x: x0, ..Default::default() };
    let ours = solve_both(&tr, &start, repeats, sqp, ipm, &name)?;
    Ok(describe(kind, &name, &tr, &start, ours))
}

/// The MPC-like re-solve: solve `p` cold with the interior point, move its initial state by
/// `moved`, and hand every solver the perturbed problem from that primal-dual solution.
fn warm_spec<M: OcpModel + Serialize + Clone>(
    kind: &str,
    p: Problem<M>,
    moved: fn(&mut agv::ocp::Ocp<M>),
    repeats: usize,
    ipm: &IpmSettings,
) -> Result<Value> {
    let name = format!("{}_warm", p.name);
    let mut ocp2 = p.ocp.clone();
    moved(&mut ocp2);
    let tr = Transcription::new(p.ocp).with_context(|| format!("transcribing {name}"))?;
    let x0 = tr.initial_point(&p.guess).with_context(|| format!("guess for {name}"))?;
    let cold = IpmSolver::new(ipm.clone()).solve(&tr, &WarmStart { x: x0, ..Default::default() });
    let tr2 = Transcription::new(ocp2).with_context(|| format!("transcribing {name}"))?;
    let start = cold.warm_start();
    // The interior point only: its warm start is the one the MPC uses. (The SQP from this
    // point does not converge on Ch. 6 within its 200 iterations: its QPs take the interior
    // point's multipliers as the start of their Hessian and elastic weights; see
    // docs/results/ocp-solvers.md.)
    let ipm_solver = uncached(ipm);
    let ours = json!({ "ipm": run_ours(&tr2, &start, repeats, &|t, w| ipm_solver.solve(t, w), &name, "ipm")? });
    let mut v = describe(kind, &name, &tr2, &start, ours);
    v["lam_g0"] = json!(start.lambda);
    v["lam_x0"] = json!(start.z_bounds);
    Ok(v)
}

/// The MPC's own warm start (`DriverSettings::warm_start`): the Ch. 5 corridor problem solved
/// cold by the interior point, its initial state moved to that solution's state at
/// T_e = 0.33 s (Table 5.2 at 20 m/s with 100 m), and the solution shifted by T_e and mapped
/// onto the same sequence (`agv::mpc::warm::map_plan`). Primal only, as the MPC starts: every
/// solver (IPOPT too) from that point, without multipliers.
fn mapped_spec(repeats: usize, sqp: &SqpSettings, ipm: &IpmSettings) -> Result<Value> {
    use agv::perception::{EdgeKind, Region, P2};
    let p = agv::mpc::constant_speed::corridor_problem();
    let tr = Transcription::new(p.ocp.clone()).context("transcribing the corridor problem")?;
    let x0 = tr.initial_point(&p.guess).context("corridor guess")?;
    let cold = IpmSolver::new(ipm.clone()).solve(&tr, &WarmStart { x: x0, ..Default::default() });
    let plan = tr.plan(&cold.x);
    let te = 0.33;
    let moved = plan.sample(te).0;
    let mut ocp = p.ocp.clone();
    ocp.initial_state = moved.iter().map(|&v| Some(v)).collect();
    let regions: Vec<Region> = catalog::ch5_regions()
        .iter()
        .enumerate()
        .map(|(i, v)| {
            Region::new(i, v.iter().map(|&(x, y)| P2::new(x, y)).collect(), vec![EdgeKind::Obstacle; v.len()], None)
        })
        .collect();
    let refs: Vec<&Region> = regions.iter().collect();
    let min_phase = ocp.phases.iter().map(|p| p.duration.0).fold(0.0, f64::max) + 0.01;
    let m = agv::mpc::warm::map_plan(&plan, te, &moved, &refs, ocp.horizon, min_phase)
        .context("mapping the corridor solution")?;
    let problem = Problem { name: "ch5_mpc_3region_mapped".into(), ocp, guess: m.guess, objective: None };
    spec("constant_speed", problem, repeats, sqp, ipm)
}

/// The interior point analysing its KKT matrix in every solve, as IPOPT (through CasADi)
/// analyses its own in every call: the repeated solves are then alike on both sides. (An MPC
/// keeps the analysis per pattern, `KktCache`; `cargo bench -p controller --bench ocp` has
/// both.)
fn uncached(ipm: &IpmSettings) -> IpmSolver {
    IpmSolver::with_cache(ipm.clone(), std::sync::Arc::new(KktCache::new(0)))
}

fn solve_both<M: OcpModel>(
    tr: &Transcription<M>,
    start: &WarmStart,
    repeats: usize,
    sqp: &SqpSettings,
    ipm: &IpmSettings,
    name: &str,
) -> Result<Value> {
    let sqp_solver = SqpSolver::new(sqp.clone());
    let ipm_solver = uncached(ipm);
    let ours_sqp = run_ours(tr, start, repeats, &|t, w| sqp_solver.solve(t, w), name, "sqp")?;
    let ours_ipm = run_ours(tr, start, repeats, &|t, w| ipm_solver.solve(t, w), name, "ipm")?;
    Ok(json!({ "sqp": ours_sqp, "ipm": ours_ipm }))
}

/// The JSON spec of a transcribed NLP from which the Python side rebuilds it in CasADi.
fn describe<M: OcpModel + Serialize>(
    kind: &str,
    name: &str,
    tr: &Transcription<M>,
    start: &WarmStart,
    ours: Value,
) -> Value {
    let (mut lo, mut hi) = (vec![0.0; tr.m()], vec![0.0; tr.m()]);
    tr.con_bounds(&mut lo, &mut hi);
    let (mut xl, mut xh) = (vec![0.0; tr.n()], vec![0.0; tr.n()]);
    tr.var_bounds(&mut xl, &mut xh);
    let ocp = tr.ocp();
    let mesh = tr.mesh_data();
    let phases: Vec<Value> = ocp
        .phases
        .iter()
        .zip(&mesh)
        .map(|(ph, ivs)| {
            json!({
                "params": ph.params,
                "constrain_end": ph.constrain_end,
                "intervals": ivs.iter().map(|(frac, l)| json!({
                    "frac": frac, "nodes": l.nodes, "weights": l.weights, "diff": l.diff,
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    let fin = |v: &[f64]| {
        v.iter()
            .map(|x| {
                if x.is_finite() {
                    json!(x)
                } else if *x > 0.0 {
                    json!("inf")
                } else {
                    json!("-inf")
                }
            })
            .collect::<Vec<_>>()
    };
    json!({
        "name": name,
        "kind": kind,
        "model": ocp.model,
        "nx": ocp.model.nx(),
        "nu": ocp.model.nu(),
        "phases": phases,
        "horizon": fin(&[ocp.horizon.0, ocp.horizon.1]),
        "x_lo": fin(&xl),
        "x_hi": fin(&xh),
        "c_lo": fin(&lo),
        "c_hi": fin(&hi),
        "x0": start.x,
        "ours": ours,
    })
}

fn renamed<M>(mut p: Problem<M>, name: &str) -> Problem<M> {
    p.name = name.into();
    p
}

fn main() -> Result<()> {
    let mut out = None;
    let mut repeats = 20usize;
    // The SQP with its defaults (its QPs are solved to 1e-8, so complementarity is tight
    // anyway); the interior point with the cross-check's settings (`common::crosscheck_ipm`);
    // `AGV_IPM_MU_STRATEGY=monotone` gives the solver's own barrier update.
    let mut settings = SqpSettings::default();
    let mut ipm = common::crosscheck_ipm();
    // AGV_IPM_MU_STRATEGY=monotone|adaptive (AGV_IPM_MU_STRATEGY_WARM for the warm re-solves) and
    // AGV_IPM_SAFEGUARD override the barrier update.
    match std::env::var("AGV_IPM_MU_STRATEGY").as_deref() {
        Ok("adaptive") => ipm.mu_strategy = MuStrategy::Adaptive,
        Ok("monotone") => ipm.mu_strategy = MuStrategy::Monotone,
        _ => {}
    }
    match std::env::var("AGV_IPM_MU_STRATEGY_WARM").as_deref() {
        Ok("adaptive") => ipm.mu_strategy_warm = MuStrategy::Adaptive,
        Ok("monotone") => ipm.mu_strategy_warm = MuStrategy::Monotone,
        _ => {}
    }
    if let Some(f) = std::env::var("AGV_IPM_SAFEGUARD").ok().and_then(|v| v.parse().ok()) {
        ipm.adaptive_mu_safeguard_factor = f;
    }
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = args.next().map(PathBuf::from),
            "--linsolver" => settings.qp_linear_solver = args.next().context("--linsolver needs a value")?,
            "--repeats" => repeats = args.next().context("--repeats needs a value")?.parse()?,
            other => bail!("unknown argument {other}"),
        }
    }
    let out = out.context("--out DIR is required")?;
    // The three-phase Bryson-Denham converges linearly (see the tests): allow more iterations.
    let mut bd3 = settings.clone();
    bd3.max_iter = 400;
    std::fs::create_dir_all(&out)?;
    let specs = vec![
        spec("double_integrator", catalog::bryson_denham(3, 4), repeats, &settings, &ipm)?,
        spec(
            "double_integrator",
            renamed(catalog::bryson_denham(1, 30), "bryson_denham_p30"),
            repeats,
            &settings,
            &ipm,
        )?,
        spec("double_integrator", catalog::min_time_double_integrator(10, 5), repeats, &settings, &ipm)?,
        spec("double_integrator", catalog::min_time_two_phase(4), repeats, &settings, &ipm)?,
        spec("double_integrator", catalog::bryson_denham_three_phase(6), repeats, &bd3, &ipm)?,
        spec("constant_speed", catalog::ch5_three_region(2, 5), repeats, &settings, &ipm)?,
        spec("constant_speed", agv::mpc::constant_speed::corridor_problem(), repeats, &settings, &ipm)?,
        spec("variable_speed", catalog::ch6_four_region(1, 8), repeats, &settings, &ipm)?,
    ];
    // The re-solves of the benchmark (`benches/ocp.rs`): Ch. 6 after 0.3 m lateral, 1 deg and
    // +0.2 m/s; Ch. 5 after 0.2 m lateral and 0.5 deg.
    let mut specs = specs;
    specs.push(warm_spec(
        "constant_speed",
        agv::mpc::constant_speed::corridor_problem(),
        |o| {
            o.initial_state[1] = Some(0.2);
            o.initial_state[2] = Some(0.5f64.to_radians());
        },
        repeats,
        &ipm,
    )?);
    specs.push(warm_spec(
        "variable_speed",
        catalog::ch6_four_region(1, 8),
        |o| {
            o.initial_state[1] = Some(0.3);
            o.initial_state[2] = Some(1f64.to_radians());
            o.initial_state[3] = Some(15.2);
        },
        repeats,
        &ipm,
    )?);
    specs.push(mapped_spec(repeats, &settings, &ipm)?);
    for (i, s) in specs.iter().enumerate() {
        let path = out.join(format!("{i:02}_{}.json", s["name"].as_str().unwrap_or("problem")));
        std::fs::write(&path, serde_json::to_string(s)?)?;
    }
    Ok(())
}
