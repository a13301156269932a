#!/usr/bin/env bash
# Chapter 5 over LIDAR noise seeds: scripts/ch5-cases.sh once per seed (two at a time, each
# OCP solve without the wall-time budget so that the runs do not depend on the machine's
# load), then one table: per case the thesis's outcome and how often each of ours occurred,
# with the range of the minimum clearance, minimum tire load and heading error.
# Writes results/ch5-seeds/seed-<N>/<case>/.
# Usage: scripts/ch5-robustness.sh [seed ...]   (default: 1 2 3 4 5)
# Environment: AGV_RUN_ARGS adds arguments to every run (e.g. "--nlp-solver ipm"),
# AGV_CH5_SEEDS_OUT replaces the output folder results/ch5-seeds.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
seeds=("$@")
[[ ${#seeds[@]} -eq 0 ]] && seeds=(1 2 3 4 5)
out="${AGV_CH5_SEEDS_OUT:-$root/results/ch5-seeds}"
extra="${AGV_RUN_ARGS:-}"
mkdir -p "$out"
scripts/build-fmu.sh >/dev/null
scripts/build-agv.sh >/dev/null
printf '%s\n' "${seeds[@]}" | xargs -P 2 -I{} env AGV_CH5_OUT="$out/seed-{}" AGV_RUN_ARGS="--lidar-seed {} --solve-budget 1000 $extra" scripts/ch5-cases.sh >/dev/null
python3 - "$out" "${seeds[@]}" <<'PY'
import json, os, sys, collections
out, seeds = sys.argv[1], sys.argv[2:]
cases = collections.OrderedDict()
for s in seeds:
    d = os.path.join(out, f"seed-{s}")
    for name in sorted(os.listdir(d)):
        p = os.path.join(d, name, "summary.json")
        if os.path.isfile(p):
            sm = json.load(open(p))
            exp = open(os.path.join(d, name, "expected.txt")).read().strip()
            cases.setdefault(name, (exp, []))[1].append(sm)
print(f"| case | thesis | ours over seeds {', '.join(seeds)} | min clearance [m] | min F_z [N] | heading error [deg] | x real time |")
print("|---|---|---|---|---|---|---|")
rng = lambda v, f: "-" if not v else (f.format(min(v)) if min(v) == max(v) else (f + " - " + f).format(min(v), max(v)))
for name, (exp, runs) in cases.items():
    counts = collections.Counter(r["outcome"] for r in runs)
    oc = ", ".join(f"{k} {v}" for k, v in counts.most_common())
    hd = [r["heading_error_deg"] for r in runs if r["heading_error_deg"] is not None]
    print(f"| {name} | {exp} | {oc} | {rng([r['min_clearance'] for r in runs], '{:.2f}')} | {rng([r['min_tire_load'] for r in runs], '{:.0f}')} | "
          f"{rng(hd, '{:.1f}')} | {rng([r['real_time_factor'] for r in runs], '{:.1f}')} |")
PY
