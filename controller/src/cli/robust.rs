//! `agv study design` (the Latin-hypercube design of Sec. 7.2 as a file) and `agv study
//! worst-case` (Algorithm 1 and the corner check of Sec. 7.4), added beside the studies of
//! [`super::study`].

use super::study;
use crate::models::VehicleParams;
use crate::robust::manoeuvres::{self, Manoeuvre, CHECK};
use crate::robust::worst_case::{self, corner, MetricKind, NamedSet, Search, SearchSettings};
use crate::robust::{self, lhd, names, ParamSet, THESIS_WORST_CASES};
use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `agv study`: the studies of [`study::Study`] and the robustness tools.
#[derive(Debug, Args)]
pub struct StudyArgs {
    #[command(subcommand)]
    pub study: AnyStudy,
}

/// Every `agv study` subcommand.
#[derive(Debug, Subcommand)]
pub enum AnyStudy {
    #[command(flatten)]
    Study(Box<study::Study>),
    /// The optimised Latin-hypercube design of Sec. 7.2 (Table 7.1's twelve factors) as a CSV
    /// file, or `--check` a design file.
    Design(DesignArgs),
    /// Algorithm 1 (Sec. 7.4.2) for the stiffest-trajectory and smallest-load worst cases
    /// on the 3-DoF model, and the 4096-corner check of Sec. 7.4.3 (S3-S6).
    WorstCase(WorstCaseArgs),
}

/// Arguments of `agv study design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// Samples (levels per dimension).
    #[arg(long, default_value_t = 50)]
    pub n: usize,
    /// Seed of the optimiser.
    #[arg(long, default_value_t = robust::DEFAULT_DESIGN_SEED)]
    pub seed: u64,
    /// Output file (the design u in [0, 1) per parameter); the factors go beside it as
    /// <stem>-factors.csv.
    #[arg(short, long, default_value = "design.csv")]
    pub out: PathBuf,
    /// Read this design file back and print its properties instead of making one.
    #[arg(long, value_name = "CSV")]
    pub check: Option<PathBuf>,
}

/// Arguments of `agv study worst-case`.
#[derive(Debug, Args)]
pub struct WorstCaseArgs {
    /// Output directory.
    #[arg(short, long, default_value = "results/study/worst-case")]
    pub out: PathBuf,
    /// Values per parameter N_v.
    #[arg(long, default_value_t = 5)]
    pub nv: usize,
    /// Passes of Algorithm 1 at most per type.
    #[arg(long, default_value_t = 8)]
    pub max_passes: usize,
    /// Worker threads [default: the available cores].
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Run `agv study ...`.
pub fn run(args: StudyArgs, quiet: bool) -> Result<u8> {
    match args.study {
        AnyStudy::Study(s) => study::run(study::StudyArgs { study: *s }, quiet),
        AnyStudy::Design(a) => design(&a, quiet).map(|()| 0),
        AnyStudy::WorstCase(a) => worst_case(&a, quiet).map(|()| 0),
    }
}

fn say(quiet: bool, text: &str) {
    if !quiet {
        println!("{text}");
    }
}

fn describe(d: &lhd::Design) -> String {
    format!(
        "{} samples x {} factors, seed {}: one sample per level {}, max |rho| {:.4} (level centres) / {:.4} (samples), min distance {:.4}, phi_p {:.4}",
        d.samples.len(),
        d.samples.first().map_or(0, Vec::len),
        d.seed,
        if d.one_per_level() { "yes" } else { "NO" },
        d.max_correlation,
        d.sample_max_correlation(),
        d.min_distance(),
        d.phi_p
    )
}

fn factors_csv(sets: &[ParamSet]) -> String {
    let mut s = format!("scenario,{}\n", names().join(","));
    for (k, p) in sets.iter().enumerate() {
        let cells: Vec<String> = p.factors.iter().map(|f| format!("{f}")).collect();
        let _ = writeln!(s, "{},{}", k + 1, cells.join(","));
    }
    s
}

fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}

fn design(a: &DesignArgs, quiet: bool) -> Result<()> {
    if let Some(p) = &a.check {
        let text = std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
        let (d, sets) = robust::read_design(&text).with_context(|| format!("{}", p.display()))?;
        say(quiet, &format!("{}: {}", p.display(), describe(&d)));
        say(quiet, &format!("{} parameter sets within Table 7.1's bounds", sets.len()));
        anyhow::ensure!(d.one_per_level(), "{}: a column has two samples in one level", p.display());
        return Ok(());
    }
    let d = lhd::optimized(a.n, 12, a.seed, &lhd::LhdSettings::default())?;
    write(&a.out, &d.to_csv(&names()))?;
    let (_, sets) = robust::read_design(&d.to_csv(&names()))?;
    let stem = a.out.file_stem().map_or("design".into(), |s| s.to_string_lossy().into_owned());
    let fpath = a.out.with_file_name(format!("{stem}-factors.csv"));
    write(&fpath, &factors_csv(&sets))?;
    say(quiet, &describe(&d));
    say(quiet, &format!("wrote {} (design) and {} (factors on the nominal values)", a.out.display(), fpath.display()));
    Ok(())
}

fn fmt_factors(f: &[f64; 12]) -> String {
    f.iter().map(|v| format!("{v:.2}")).collect::<Vec<_>>().join(" ")
}

fn votes_csv(s: &Search) -> String {
    let mut out = String::from(
        "pass,parameter,n_safe,n_in,n_de,n_ot,r_in,r_de,r_ot,vote_in,vote_de,vote_ot,argmin_lower,argmin_upper,choice,by_vote\n",
    );
    for (k, p) in s.passes.iter().enumerate() {
        for v in &p.votes {
            let n = v.normalised_votes();
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{:.6},{:.6},{:.6},{:.4},{:.4},{:.4},{},{},{:?},{}",
                k + 1,
                v.name,
                v.n_safe,
                v.n_in,
                v.n_de,
                v.n_ot,
                v.r_in,
                v.r_de,
                v.r_ot,
                n[0],
                n[1],
                n[2],
                v.argmin_lower,
                v.argmin_upper,
                v.choice,
                v.by_vote
            );
        }
    }
    out
}

fn votes_md(s: &Search, unit: &str) -> String {
    let mut out = String::new();
    for (k, p) in s.passes.iter().enumerate() {
        let _ = writeln!(out, "\nPass {} from [{}] -> [{}]\n", k + 1, fmt_factors(&p.reference), fmt_factors(&p.worst));
        let _ = writeln!(
            out,
            "| parameter | safe | N_in | N_de | N_ot | R_in [{unit}] | R_de [{unit}] | R_ot [{unit}] | vote in/de/ot | min at lower/upper | worst |"
        );
        out.push_str("|---|---|---|---|---|---|---|---|---|---|---|\n");
        for v in &p.votes {
            let n = v.normalised_votes();
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.2} / {:.2} / {:.2} | {} / {} | {:?}{} |",
                v.name,
                v.n_safe,
                v.n_in,
                v.n_de,
                v.n_ot,
                v.r_in,
                v.r_de,
                v.r_ot,
                n[0],
                n[1],
                n[2],
                v.argmin_lower,
                v.argmin_upper,
                v.choice,
                if v.by_vote { "" } else { " (by the minima)" }
            );
        }
    }
    out
}

/// Which factors of `found` agree with the thesis's scenario `name`.
fn compare(name: &str, found: &[f64; 12]) -> Option<(usize, Vec<&'static str>)> {
    let (_, want) = THESIS_WORST_CASES.iter().find(|(n, _)| *n == name)?;
    let differ: Vec<&'static str> =
        (0..12).filter(|&i| (found[i] - want[i]).abs() > 1e-9).map(|i| robust::TABLE_7_1[i].name).collect();
    Some((12 - differ.len(), differ))
}

fn worst_case(a: &WorstCaseArgs, quiet: bool) -> Result<()> {
    anyhow::ensure!(a.nv >= 2, "--nv {}: Algorithm 1 needs at least 2 values per parameter", a.nv);
    std::fs::create_dir_all(&a.out).with_context(|| format!("cannot create {}", a.out.display()))?;
    let threads = a.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
    let settings = SearchSettings { nv: a.nv, max_passes: a.max_passes, threads };
    // The thesis's own 3-DoF model (Table 6.1's K's), as its Fig. 7.4 example was made with.
    let base = VehicleParams::default();
    let ms = manoeuvres::table_7_2();
    let eval = worst_case::ModelEval { base: &base, manoeuvres: &ms };
    let started = std::time::Instant::now();
    let nominal_safe =
        worst_case::par_map(ms.len(), threads, |j| eval.metrics(&[1.0; 12], j).safe).into_iter().filter(|&s| s).count();
    let fig = manoeuvres::metrics(&eval.model(&[1.0; 12]), &manoeuvres::FIG_7_4);
    say(
        quiet,
        &format!(
            "{} manoeuvres, {} safe on the nominal model; Fig. 7.4 example: M_load {:.0} N, M_traj {:.1} m^2",
            ms.len(),
            nominal_safe,
            fig.m_load,
            fig.m_traj
        ),
    );
    let mut searches = Vec::new();
    let mut timing = Vec::new();
    for kind in [MetricKind::Traj, MetricKind::Load] {
        let t = std::time::Instant::now();
        let f = |s: &[f64; 12], j: usize| {
            let m = eval.metrics(s, j);
            (kind.of(&m), m.safe)
        };
        let s = worst_case::search(kind, ms.len(), &f, &settings);
        timing.push((kind, t.elapsed().as_secs_f64()));
        say(
            quiet,
            &format!(
                "Algorithm 1 ({}): {} passes{}, [{}] in {:.1} s",
                kind.name(),
                s.passes.len(),
                if s.converged { "" } else { " (NOT converged)" },
                fmt_factors(&s.worst),
                t.elapsed().as_secs_f64()
            ),
        );
        write(&a.out.join(format!("votes-{}.csv", kind.name())), &votes_csv(&s))?;
        searches.push(s);
    }
    let (s1, s2) = (searches[0].worst, searches[1].worst);
    // The corner check on A, B, C.
    let t = std::time::Instant::now();
    let checks: Vec<_> = CHECK.iter().map(|(_, m)| worst_case::corner_check(&base, m, threads)).collect();
    let corner_time = t.elapsed().as_secs_f64();
    let mut corners = String::from("corner");
    for n in names() {
        let _ = write!(corners, ",{n}");
    }
    for (n, _) in CHECK {
        let _ = write!(corners, ",m_load_{n},m_traj_{n}");
    }
    corners.push('\n');
    for c in 0..worst_case::N_CORNERS {
        let _ = write!(corners, "{c},{}", corner(c).map(|f| format!("{f}")).join(","));
        for ch in &checks {
            let _ = write!(corners, ",{:.3},{:.4}", ch.metrics[c].m_load, ch.metrics[c].m_traj);
        }
        corners.push('\n');
    }
    write(&a.out.join("corners.csv"), &corners)?;
    let mut envelope = String::from("manoeuvre,corner,samples,first_time,m_load\n");
    for ((n, _), ch) in CHECK.iter().zip(&checks) {
        for e in &ch.envelope {
            let _ = writeln!(envelope, "{n},{},{},{:.2},{:.3}", e.corner, e.samples, e.first_time, e.m_load);
        }
    }
    write(&a.out.join("envelope.csv"), &envelope)?;
    // S3: the stiffest corner under hard deceleration (C, Fig. 7.11c); S4...: the less likely
    // smallest-load cases on the envelopes of the decelerating B and C (Fig. 7.13b-c).
    let mut found: Vec<NamedSet> = vec![
        NamedSet { name: "S1".into(), source: "Algorithm 1, M_traj".into(), set: ParamSet { factors: s1 } },
        NamedSet { name: "S2".into(), source: "Algorithm 1, M_load".into(), set: ParamSet { factors: s2 } },
    ];
    let c_check = &checks[2];
    found.push(NamedSet {
        name: "S3".into(),
        source: "corner check: the smallest M_traj on manoeuvre C".into(),
        set: ParamSet { factors: corner(c_check.stiffest) },
    });
    let less = worst_case::less_likely_load(&checks[1..], &s2, &base, worst_case::ENVELOPE_SHARE);
    for (k, (c, e)) in less.into_iter().enumerate() {
        let source = format!(
            "corner check: on the smallest-load envelope of manoeuvre {} ({} samples from {:.2} s), M_load {:.0} N below S2's",
            CHECK[1 + c].0, e.samples, e.first_time, e.m_load
        );
        found.push(NamedSet { name: format!("S{}", 4 + k), source, set: ParamSet { factors: corner(e.corner) } });
    }
    write(&a.out.join("scenarios.json"), &serde_json::to_string_pretty(&found)?)?;
    let total = started.elapsed().as_secs_f64();
    write(
        &a.out.join("report.md"),
        &report(a, &searches, &checks, &found, &eval, nominal_safe, &fig, &timing, corner_time, total),
    )?;
    for s in &found {
        let cmp = compare(&s.name, &s.set.factors)
            .map(|(n, d)| {
                format!(
                    "{n}/12 agree with the thesis{}",
                    if d.is_empty() { String::new() } else { format!(" (differ: {})", d.join(", ")) }
                )
            })
            .unwrap_or_else(|| "no thesis counterpart".into());
        say(quiet, &format!("{}: [{}] {}: {}", s.name, fmt_factors(&s.set.factors), s.source, cmp));
    }
    say(quiet, &format!("wrote {} in {total:.1} s", a.out.display()));
    Ok(())
}

#[allow(clippy::too_many_arguments)] // the pieces of one report
fn report(
    a: &WorstCaseArgs,
    searches: &[Search],
    checks: &[worst_case::CornerCheck],
    found: &[NamedSet],
    eval: &worst_case::ModelEval,
    nominal_safe: usize,
    fig: &manoeuvres::Metrics,
    timing: &[(MetricKind, f64)],
    corner_time: f64,
    total: f64,
) -> String {
    let mut r = String::from("# Worst-case search (Sec. 7.4)\n\n");
    let _ = writeln!(
        r,
        "`agv study worst-case --nv {} --max-passes {}`: the 3-DoF model with Table 6.1's coefficients, {} manoeuvres of Table 7.2 ({} safe on the nominal model), 2 s open loop, RK4 at {} s.\n",
        a.nv,
        a.max_passes,
        eval.manoeuvres.len(),
        nominal_safe,
        manoeuvres::STEP
    );
    let _ = writeln!(r, "Fig. 7.4 example (U0 16 m/s, a_x -1 m/s^2, delta 3 deg): M_load {:.0} N (thesis 1.72 kN), M_traj {:.1} m^2 (thesis 128 m^2).\n", fig.m_load, fig.m_traj);
    let _ = writeln!(
        r,
        "Run time: {:.1} s in all ({} threads): ",
        total,
        a.threads.map_or("all".into(), |t| t.to_string())
    );
    for (k, t) in timing {
        let _ = write!(r, "Algorithm 1 {} {t:.1} s; ", k.name());
    }
    let _ = writeln!(r, "corner check {corner_time:.1} s.\n");
    r.push_str("## The scenarios found against Tables 7.3 / 7.4\n\n| scenario | ");
    r.push_str(&names().join(" | "));
    r.push_str(" | agree | how found |\n|---|");
    r.push_str(&"---|".repeat(14));
    r.push('\n');
    for s in found {
        let thesis = THESIS_WORST_CASES.iter().find(|(n, _)| *n == s.name);
        let cells: Vec<String> = (0..12)
            .map(|i| {
                let f = s.set.factors[i];
                match thesis {
                    Some((_, t)) if (t[i] - f).abs() > 1e-9 => format!("**{f:.2}** ({:.2})", t[i]),
                    _ => format!("{f:.2}"),
                }
            })
            .collect();
        let agree = compare(&s.name, &s.set.factors).map_or("-".into(), |(n, _)| format!("{n}/12"));
        let _ = writeln!(r, "| {} | {} | {} | {} |", s.name, cells.join(" | "), agree, s.source);
    }
    r.push_str("\nBold: differs from the thesis (its value in brackets).\n\n## Corner check (Sec. 7.4.3)\n\n");
    r.push_str("| manoeuvre | stiffest corner | its M_traj | corners stiffer than S1 | smallest-load corner | its M_load [N] | corners below S2 | envelope (corner: samples) |\n|---|---|---|---|---|---|---|---|\n");
    for ((n, m), ch) in CHECK.iter().zip(checks) {
        let env: Vec<String> = ch.envelope.iter().map(|e| format!("{}: {}", e.corner, e.samples)).collect();
        let _ = writeln!(
            r,
            "| {n} ({} m/s, {:+} m/s^2, {} deg) | {} | {:.2} | {} | {} | {:.0} | {} | {} |",
            m.u0,
            m.ax,
            m.delta_deg,
            ch.stiffest,
            ch.metrics[ch.stiffest].m_traj,
            ch.rank(eval, &found[0].set.factors, MetricKind::Traj),
            ch.smallest_load,
            ch.metrics[ch.smallest_load].m_load,
            ch.rank(eval, &found[1].set.factors, MetricKind::Load),
            env.join(", ")
        );
    }
    r.push_str("\nThe thesis's S1-S6 on the check manoeuvres (M_load [N] / M_traj [m^2]):\n\n| scenario | A | B | C |\n|---|---|---|---|\n");
    let nominal = [("S0", [1.0; 12])];
    for (n, f) in nominal.iter().chain(THESIS_WORST_CASES.iter()) {
        let cells: Vec<String> = CHECK
            .iter()
            .map(|(_, m): &(&str, Manoeuvre)| {
                let x = manoeuvres::metrics(&eval.model(f), m);
                format!("{:.0} / {:.2}", x.m_load, x.m_traj)
            })
            .collect();
        let _ = writeln!(r, "| {n} | {} |", cells.join(" | "));
    }
    for s in searches {
        let _ = writeln!(
            r,
            "\n## Algorithm 1, {} metric ({} passes{})",
            s.kind.name(),
            s.passes.len(),
            if s.converged { ", converged" } else { ", not converged" }
        );
        r.push_str(&votes_md(s, if s.kind == MetricKind::Load { "N" } else { "m^2" }));
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_design_file_is_written_and_read_back_as_parameter_sets() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("d.csv");
        design(&DesignArgs { n: 20, seed: 3, out: out.clone(), check: None }, true).unwrap();
        let text = std::fs::read_to_string(&out).unwrap();
        let (d, sets) = robust::read_design(&text).unwrap();
        assert_eq!((d.samples.len(), d.seed), (20, 3));
        assert!(d.one_per_level() && d.max_correlation <= 0.1);
        // The factors file beside it holds the same sets.
        let factors = std::fs::read_to_string(dir.path().join("d-factors.csv")).unwrap();
        let rows: Vec<&str> = factors.lines().collect();
        assert_eq!(rows.len(), 21);
        assert!(rows[0].starts_with("scenario,Ms,Mu"));
        let first: Vec<f64> = rows[1].split(',').skip(1).map(|c| c.parse().unwrap()).collect();
        assert_eq!(first, sets[0].factors.to_vec());
        // --check accepts it and refuses a broken file.
        design(&DesignArgs { n: 0, seed: 0, out: PathBuf::new(), check: Some(out.clone()) }, true).unwrap();
        std::fs::write(&out, text.replace("Ms,", "Mx,")).unwrap();
        assert!(design(&DesignArgs { n: 0, seed: 0, out: PathBuf::new(), check: Some(out) }, true).is_err());
    }
}
