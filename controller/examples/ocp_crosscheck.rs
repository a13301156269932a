//! Rust side of `scripts/ocp-crosscheck.sh`: solves the cross-check problems repeatedly and
//! writes, per problem, a JSON spec (model parameters, mesh with the LGR data, bounds, the
//! initial NLP point) plus our result and timings, from which the Python side rebuilds the
//! identical NLP in CasADi.
//!
//! Both our NLP solvers run every problem from the same initial point: the SQP (Clarabel QPs)
//! and the interior-point method; each result goes into the spec under `ours.<solver>`.
//!
//! Usage: `ocp_crosscheck --out DIR [--repeats K] [--linsolver qdldl|faer|auto]`

use agv::nlp::{IpmSettings, IpmSolver, Nlp, SqpSettings, SqpSolver, WarmStart};
use agv::ocp::catalog::{self, Problem};
use agv::ocp::{OcpModel, Transcription};
use anyhow::{bail, Context, Result};
use serde::Serialize;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::time::Instant;

/// Our result of one solver: status, objective, violation, timings and the solution.
fn run_ours<P: Nlp>(tr: &P, x0: &[f64], repeats: usize, solve: &dyn Fn(&P, &WarmStart) -> agv::nlp::sqp::SqpResult, name: &str, solver: &str) -> Result<Value> {
    let mut times = Vec::new();
    let mut result = None;
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        let r = solve(tr, &WarmStart { x: x0.to_vec(), ..Default::default() });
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
    eprintln!("{solver} {name}: {:?} J={:.12e} viol={viol:.1e} iters={} median {median:.2} ms", r.status, r.objective, r.stats.iterations);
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

fn spec<M: OcpModel + Serialize>(kind: &str, p: Problem<M>, repeats: usize, sqp: &SqpSettings, ipm: &IpmSettings) -> Result<Value> {
    let name = p.name.clone();
    let guess = p.guess.clone();
    let tr = Transcription::new(p.ocp).with_context(|| format!("transcribing {name}"))?;
    let x0 = tr.initial_point(&guess).with_context(|| format!("guess for {name}"))?;
    let sqp_solver = SqpSolver::new(sqp.clone());
    let ipm_solver = IpmSolver::new(ipm.clone());
    let ours_sqp = run_ours(&tr, &x0, repeats, &|t, w| sqp_solver.solve(t, w), &name, "sqp")?;
    let ours_ipm = run_ours(&tr, &x0, repeats, &|t, w| ipm_solver.solve(t, w), &name, "ipm")?;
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
    let fin = |v: &[f64]| v.iter().map(|x| if x.is_finite() { json!(x) } else if *x > 0.0 { json!("inf") } else { json!("-inf") }).collect::<Vec<_>>();
    Ok(json!({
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
        "x0": x0,
        "ours": { "sqp": ours_sqp, "ipm": ours_ipm },
    }))
}

fn renamed<M>(mut p: Problem<M>, name: &str) -> Problem<M> {
    p.name = name.into();
    p
}

fn main() -> Result<()> {
    let mut out = None;
    let mut repeats = 20usize;
    // The SQP with its defaults (its QPs are solved to 1e-8, so complementarity is tight
    // anyway); the interior-point method with complementarity and stationarity at 1e-8, since
    // its objective is off by about the final barrier parameter times the bound count.
    let mut settings = SqpSettings::default();
    let ipm = IpmSettings { tol_stationarity: 1e-8, tol_complementarity: 1e-8, ..IpmSettings::default() };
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
        spec("double_integrator", renamed(catalog::bryson_denham(1, 30), "bryson_denham_p30"), repeats, &settings, &ipm)?,
        spec("double_integrator", catalog::min_time_double_integrator(10, 5), repeats, &settings, &ipm)?,
        spec("double_integrator", catalog::min_time_two_phase(4), repeats, &settings, &ipm)?,
        spec("double_integrator", catalog::bryson_denham_three_phase(6), repeats, &bd3, &ipm)?,
        spec("constant_speed", catalog::ch5_three_region(2, 5), repeats, &settings, &ipm)?,
        spec("variable_speed", catalog::ch6_four_region(1, 8), repeats, &settings, &ipm)?,
    ];
    for (i, s) in specs.iter().enumerate() {
        let path = out.join(format!("{i:02}_{}.json", s["name"].as_str().unwrap_or("problem")));
        std::fs::write(&path, serde_json::to_string(s)?)?;
    }
    Ok(())
}
