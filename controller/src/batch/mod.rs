//! The batch runner: a list of named runs executed in parallel, each into its own directory,
//! written atomically, so a study resumes where it stopped and scales out by shards.
//!
//! - Run `id` is written into the temporary sibling `.tmp-<id>` and renamed to `<id>` when
//!   complete, with its [`Record`] in `record.json`: a directory named `<id>` is always a
//!   complete run. Resuming skips complete runs and removes this shard's stale temporaries.
//! - Workers: `jobs` threads take the pending runs in order; a progress bar with the
//!   estimated time left (hidden when stderr is not a terminal).
//! - A run that panics is recorded as `panicked`, one that fails as `error`; the job itself
//!   says `over_budget` when it stopped at its wall-time budget (the runner hands it a
//!   deadline).
//! - [`Shard`] i/n: run k belongs to shard k mod n (round robin: each shard gets a mix).
//! - [`collect`] gathers the records of one or more output directories (the shards) for the
//!   tables; the same function serves an unsharded run, so merged tables equal unsharded ones.
//!
//! Interruption: the `agv` binary exits on SIGINT/SIGTERM/SIGHUP with 128 + signal
//! (`fmu::cleanup`); in-flight runs are abandoned as temporaries, never counted, and run again
//! on resume. `docs/batch.md` documents the layout, sharding and cluster scripts.

pub mod failure;
pub mod random_fields;
pub mod robustness;

use anyhow::{bail, ensure, Context, Result};
use serde::{Deserialize, Serialize};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The record of a run, in `record.json`.
pub const RECORD: &str = "record.json";
/// The study's manifest in the output directory: which study, with which parameters.
pub const MANIFEST: &str = "study.json";
/// Prefix of a run's temporary directory.
pub const TMP_PREFIX: &str = ".tmp-";

/// One run to do: its position in the study (fixes its shard) and its directory name.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    pub index: usize,
    pub id: String,
    /// What the summary must record of the run besides its result (seed, settings, ...).
    pub meta: serde_json::Value,
}

/// How a run ended, as far as the runner is concerned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The job ran to its end (its own outcome is in the record's data).
    Done,
    /// Stopped at its wall-time budget.
    OverBudget,
    /// The job panicked (a bug: the message is recorded).
    Panicked,
    /// The job returned an error.
    Error,
}

/// What a job hands back: its status (`Done` or `OverBudget`) and its data for the tables.
#[derive(Clone, Debug, PartialEq)]
pub struct JobOutput {
    pub status: Status,
    pub data: serde_json::Value,
}

/// The record of a finished run (`record.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    pub index: usize,
    pub id: String,
    pub status: Status,
    /// The error or panic message.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    pub meta: serde_json::Value,
    pub data: serde_json::Value,
    /// Wall time of the run [s] (not in the tables: it differs between machines).
    pub wall_time: f64,
}

/// A deterministic round-robin slice of the runs: run k belongs to shard `k mod count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self { index: 0, count: 1 }
    }
}

impl Shard {
    /// `i/n` with 0 <= i < n.
    pub fn parse(s: &str) -> Result<Self> {
        let (i, n) = s.split_once('/').with_context(|| format!("shard `{s}`: expected i/n, e.g. 0/4"))?;
        let (i, n): (usize, usize) = (
            i.trim().parse().with_context(|| format!("shard `{s}`: index `{i}` is not a number"))?,
            n.trim().parse().with_context(|| format!("shard `{s}`: count `{n}` is not a number"))?,
        );
        Self::new(i, n)
    }

    pub fn new(index: usize, count: usize) -> Result<Self> {
        ensure!(count >= 1, "shard count {count}: must be at least 1");
        ensure!(index < count, "shard index {index}: must be below the shard count {count} (indices from 0)");
        Ok(Self { index, count })
    }

    pub fn owns(&self, run_index: usize) -> bool {
        run_index % self.count == self.index
    }

    pub fn is_whole(&self) -> bool {
        self.count == 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// How to run a batch.
#[derive(Clone, Debug)]
pub struct Options {
    /// Worker threads (at least 1).
    pub jobs: usize,
    pub shard: Shard,
    /// Wall-time budget of one run, handed to the job as a deadline.
    pub run_budget: Duration,
    /// The progress bar's label.
    pub label: String,
    /// Show the progress bar (it hides itself when stderr is not a terminal).
    pub progress: bool,
}

/// What a batch did.
#[derive(Clone, Debug)]
pub struct Report {
    /// The records of this shard's runs, in run order (resumed and new).
    pub records: Vec<Record>,
    /// Runs skipped because they were complete already.
    pub resumed: usize,
    /// Runs executed now.
    pub executed: usize,
    /// Stale temporaries removed.
    pub stale_removed: usize,
    pub wall_time: f64,
}

/// The context a job runs in: its temporary directory and its deadline.
pub struct RunContext<'a> {
    pub dir: &'a Path,
    pub deadline: Instant,
    pub budget: Duration,
}

fn read_record(dir: &Path) -> Result<Record> {
    let p = dir.join(RECORD);
    let text = std::fs::read_to_string(&p).with_context(|| format!("cannot read {}", p.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{}: not a run record", p.display()))
}

fn write_json(path: &Path, v: &impl Serialize) -> Result<()> {
    let bytes = serde_json::to_vec_pretty(v)?;
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

/// Write the study's manifest into `out`, or check that the one there is the same study
/// (a resumed or sharded study must not mix parameters).
pub fn ensure_manifest(out: &Path, manifest: &serde_json::Value) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let p = out.join(MANIFEST);
    if p.exists() {
        let old = read_manifest(out)?;
        if &old != manifest {
            bail!(
                "{} holds another study (its {} differs: {}); use another --out or remove it",
                out.display(),
                MANIFEST,
                first_difference(&old, manifest)
            );
        }
        return Ok(());
    }
    // Atomic too: shards starting together on a shared file system each write it whole.
    let tmp = out.join(format!("{TMP_PREFIX}{MANIFEST}.{}", std::process::id()));
    write_json(&tmp, manifest)?;
    std::fs::rename(&tmp, &p).with_context(|| format!("cannot write {}", p.display()))
}

pub fn read_manifest(out: &Path) -> Result<serde_json::Value> {
    let p = out.join(MANIFEST);
    let text = std::fs::read_to_string(&p)
        .with_context(|| format!("cannot read {} (not a study output directory?)", p.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{}: not a study manifest", p.display()))
}

/// The first key (as a JSON pointer) where two manifests differ.
fn first_difference(a: &serde_json::Value, b: &serde_json::Value) -> String {
    fn walk(a: &serde_json::Value, b: &serde_json::Value, at: String) -> Option<String> {
        match (a, b) {
            (serde_json::Value::Object(x), serde_json::Value::Object(y)) => {
                x.keys().chain(y.keys()).find_map(|k| match (x.get(k), y.get(k)) {
                    (Some(u), Some(v)) => walk(u, v, format!("{at}/{k}")),
                    _ => Some(format!("{at}/{k}")),
                })
            }
            _ if a != b => Some(format!("{at}: {a} vs {b}")),
            _ => None,
        }
    }
    walk(a, b, String::new()).unwrap_or_default()
}

/// Run `runs` (this shard's part) into `out`, skipping complete ones; `job` executes one run
/// into the directory of its context and returns its data.
pub fn run<F>(out: &Path, runs: &[RunSpec], opts: &Options, job: F) -> Result<Report>
where
    F: Fn(&RunSpec, &RunContext) -> Result<JobOutput> + Sync,
{
    let started = Instant::now();
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mine: Vec<&RunSpec> = runs.iter().filter(|r| opts.shard.owns(r.index)).collect();
    let mut done: Vec<Record> = Vec::new();
    let mut pending: Vec<&RunSpec> = Vec::new();
    let mut stale_removed = 0;
    for r in &mine {
        ensure!(!r.id.is_empty() && !r.id.starts_with('.') && !r.id.contains(['/', '\\']), "bad run id `{}`", r.id);
        let tmp = out.join(format!("{TMP_PREFIX}{}", r.id));
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).with_context(|| format!("cannot remove {}", tmp.display()))?;
            stale_removed += 1;
        }
        let dir = out.join(&r.id);
        match read_record(&dir) {
            Ok(rec) if rec.index == r.index && rec.id == r.id => done.push(rec),
            Ok(_) => bail!("{} holds another run than #{} `{}`", dir.display(), r.index, r.id),
            Err(_) if dir.exists() => {
                // Only a rename makes `<id>`: a directory without a record was not made here.
                bail!("{} exists but holds no run record; remove it to run it again", dir.display())
            }
            Err(_) => pending.push(r),
        }
    }
    if stale_removed > 0 {
        log::info!("removed {stale_removed} unfinished run(s) of an earlier attempt");
    }
    if !done.is_empty() {
        log::info!("{} of {} run(s) of shard {} are complete already", done.len(), mine.len(), opts.shard);
    }
    let bar = progress_bar(opts, pending.len() as u64);
    let next = AtomicUsize::new(0);
    let fresh: Mutex<Vec<Record>> = Mutex::new(Vec::new());
    let first_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    std::thread::scope(|s| {
        for _ in 0..opts.jobs.max(1).min(pending.len().max(1)) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some(spec) = pending.get(k) else { break };
                match execute(out, spec, opts, &job) {
                    Ok(rec) => {
                        if rec.status != Status::Done {
                            bar.suspend(|| {
                                log::warn!(
                                    "run {} {:?}{}",
                                    rec.id,
                                    rec.status,
                                    rec.message.as_deref().map(|m| format!(": {m}")).unwrap_or_default()
                                )
                            });
                        }
                        fresh.lock().unwrap_or_else(|e| e.into_inner()).push(rec);
                        bar.inc(1);
                    }
                    Err(e) => {
                        // The runner's own failure (disk full, ...): stop taking runs.
                        first_error.lock().unwrap_or_else(|e| e.into_inner()).get_or_insert(e);
                        next.store(pending.len(), Ordering::SeqCst);
                        break;
                    }
                }
            });
        }
    });
    bar.finish_and_clear();
    if let Some(e) = first_error.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e.context(format!("batch in {}", out.display())));
    }
    let fresh = fresh.into_inner().unwrap_or_else(|e| e.into_inner());
    let executed = fresh.len();
    let resumed = done.len();
    done.extend(fresh);
    done.sort_by_key(|r| r.index);
    Ok(Report { records: done, resumed, executed, stale_removed, wall_time: started.elapsed().as_secs_f64() })
}

fn progress_bar(opts: &Options, len: u64) -> indicatif::ProgressBar {
    if !opts.progress {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} {prefix} [{bar:40}] {pos}/{len} ({elapsed} elapsed, about {eta} left)",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_prefix(opts.label.clone());
    bar.enable_steady_tick(Duration::from_millis(500));
    bar
}

/// Run one job into its temporary directory, record it and rename it into place.
fn execute<F>(out: &Path, spec: &RunSpec, opts: &Options, job: &F) -> Result<Record>
where
    F: Fn(&RunSpec, &RunContext) -> Result<JobOutput> + Sync,
{
    let tmp = out.join(format!("{TMP_PREFIX}{}", spec.id));
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).with_context(|| format!("cannot remove {}", tmp.display()))?;
    }
    std::fs::create_dir_all(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let started = Instant::now();
    let ctx = RunContext { dir: &tmp, deadline: started + opts.run_budget, budget: opts.run_budget };
    let result = catch_unwind(AssertUnwindSafe(|| job(spec, &ctx)));
    let (status, message, data) = match result {
        Ok(Ok(o)) => (o.status, None, o.data),
        Ok(Err(e)) => (Status::Error, Some(format!("{e:#}")), serde_json::Value::Null),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into());
            (Status::Panicked, Some(msg), serde_json::Value::Null)
        }
    };
    let rec = Record {
        index: spec.index,
        id: spec.id.clone(),
        status,
        message,
        meta: spec.meta.clone(),
        data,
        wall_time: started.elapsed().as_secs_f64(),
    };
    write_json(&tmp.join(RECORD), &rec)?;
    let dir = out.join(&spec.id);
    std::fs::rename(&tmp, &dir).with_context(|| format!("cannot rename {} to {}", tmp.display(), dir.display()))?;
    Ok(rec)
}

/// The records of every complete run under the output directories `dirs` (temporaries are
/// never counted), in run order; the same run in two directories must agree. With the
/// directories where each was found.
pub fn collect(dirs: &[PathBuf]) -> Result<Vec<(Record, PathBuf)>> {
    let mut all: Vec<(Record, PathBuf)> = Vec::new();
    for d in dirs {
        let entries = std::fs::read_dir(d).with_context(|| format!("cannot read {}", d.display()))?;
        for e in entries {
            let e = e.with_context(|| format!("cannot read {}", d.display()))?;
            let name = e.file_name().to_string_lossy().into_owned();
            let path = e.path();
            if name.starts_with('.') || !path.join(RECORD).is_file() {
                continue;
            }
            let rec = read_record(&path)?;
            ensure!(rec.id == name, "{}: the record names run `{}`", path.display(), rec.id);
            all.push((rec, path));
        }
    }
    all.sort_by_key(|a| a.0.index);
    let mut out: Vec<(Record, PathBuf)> = Vec::with_capacity(all.len());
    for (rec, path) in all {
        if let Some((prev, prev_path)) = out.last() {
            if prev.index == rec.index {
                ensure!(
                    prev.id == rec.id && prev.status == rec.status && prev.data == rec.data,
                    "run #{} differs between {} and {}",
                    rec.index,
                    prev_path.display(),
                    path.display()
                );
                continue;
            }
        }
        out.push((rec, path));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn specs(n: usize) -> Vec<RunSpec> {
        (0..n).map(|k| RunSpec { index: k, id: format!("run-{k:03}"), meta: serde_json::json!({ "k": k }) }).collect()
    }

    fn opts(jobs: usize, shard: Shard) -> Options {
        Options { jobs, shard, run_budget: Duration::from_secs(60), label: "test".into(), progress: false }
    }

    fn square(spec: &RunSpec, ctx: &RunContext) -> Result<JobOutput> {
        std::fs::write(ctx.dir.join("out.txt"), format!("{}", spec.index * spec.index))?;
        Ok(JobOutput { status: Status::Done, data: serde_json::json!(spec.index * spec.index) })
    }

    #[test]
    fn batch_shard_parses_and_slices_round_robin() {
        assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
        for bad in ["5/5", "1", "a/2", "0/0"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let s = Shard::new(1, 3).unwrap();
        let owned: Vec<usize> = (0..10).filter(|&k| s.owns(k)).collect();
        assert_eq!(owned, vec![1, 4, 7]);
    }

    #[test]
    fn batch_runs_every_run_once_skips_complete_ones_and_ignores_temporaries() {
        let dir = tempfile::tempdir().unwrap();
        let runs = specs(7);
        // A stale temporary of run 3 and a foreign hidden directory: neither is counted.
        std::fs::create_dir_all(dir.path().join(".tmp-run-003")).unwrap();
        std::fs::write(dir.path().join(".tmp-run-003").join(RECORD), "{ half").unwrap();
        let r = run(dir.path(), &runs, &opts(3, Shard::default()), square).unwrap();
        assert_eq!((r.executed, r.resumed, r.stale_removed), (7, 0, 1));
        assert_eq!(r.records.iter().map(|x| x.index).collect::<Vec<_>>(), (0..7).collect::<Vec<_>>());
        assert!(!dir.path().join(".tmp-run-003").exists());
        assert_eq!(std::fs::read_to_string(dir.path().join("run-004/out.txt")).unwrap(), "16");
        // Again: nothing to do, the same records.
        let again = run(dir.path(), &runs, &opts(2, Shard::default()), |_: &RunSpec, _: &RunContext| {
            panic!("no run should execute")
        })
        .unwrap();
        assert_eq!((again.executed, again.resumed), (0, 7));
        assert_eq!(again.records, r.records);
    }

    #[test]
    fn batch_records_panics_and_errors_and_shards_merge_to_the_whole() {
        let flaky = |spec: &RunSpec, ctx: &RunContext| -> Result<JobOutput> {
            match spec.index {
                2 => panic!("boom {}", spec.index),
                5 => bail!("no such thing"),
                _ => square(spec, ctx),
            }
        };
        let runs = specs(8);
        let whole = tempfile::tempdir().unwrap();
        let w = run(whole.path(), &runs, &opts(2, Shard::default()), flaky).unwrap();
        assert_eq!(w.records[2].status, Status::Panicked);
        assert_eq!(w.records[2].message.as_deref(), Some("boom 2"));
        assert_eq!(w.records[5].status, Status::Error);
        let parts: Vec<tempfile::TempDir> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
        for (i, d) in parts.iter().enumerate() {
            let r = run(d.path(), &runs, &opts(1, Shard::new(i, 3).unwrap()), flaky).unwrap();
            assert!(r.records.iter().all(|x| x.index % 3 == i));
        }
        let dirs: Vec<PathBuf> = parts.iter().map(|d| d.path().to_path_buf()).collect();
        let merged: Vec<Record> = collect(&dirs).unwrap().into_iter().map(|x| x.0).collect();
        let strip = |v: &[Record]| v.iter().map(|r| (r.index, r.status, r.data.clone())).collect::<Vec<_>>();
        assert_eq!(strip(&merged), strip(&w.records));
    }

    #[test]
    fn batch_manifest_refuses_another_study() {
        let dir = tempfile::tempdir().unwrap();
        let a = serde_json::json!({ "study": "x", "n": 4 });
        ensure_manifest(dir.path(), &a).unwrap();
        ensure_manifest(dir.path(), &a).unwrap();
        let e = ensure_manifest(dir.path(), &serde_json::json!({ "study": "x", "n": 5 })).unwrap_err();
        assert!(format!("{e:#}").contains("/n: 4 vs 5"), "{e:#}");
    }
}
