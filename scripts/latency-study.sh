#!/usr/bin/env bash
# The delay-aware closed loop against the paused one: Chapter 5 test cases 1-3 (test case 1
# at 20 m/s) and Chapter 6 test cases 1-3 (variable speed, pedal mode) over LIDAR seeds, once
# with the plant paused while the controller plans and once per latency given (`agv run
# --latency`). Writes results/latency/<mode>/<case>-seed<N>/ and prints one table row per
# case and mode: the outcomes over the seeds, the steps that missed their deadline and the
# fail-safe steps.
# Usage: scripts/latency-study.sh [LATENCY ...]   (default: 0.2; "measured" is allowed)
# Environment: AGV_SEEDS (default "1 2 3 4 5"), AGV_CASES (a filter on the case names),
# AGV_RUN_ARGS (added to every run), AGV_LATENCY_OUT (default results/latency), AGV_BIN (an
# agv binary to use instead of building one).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
fmu="$(scripts/build-fmu.sh | tail -n 1)"
agv="${AGV_BIN:-$(scripts/build-agv.sh | tail -n 1)}"
out="${AGV_LATENCY_OUT:-$root/results/latency}"
seeds="${AGV_SEEDS:-1 2 3 4 5}"
extra="${AGV_RUN_ARGS:-}"
filter="${AGV_CASES:-}"
latencies=("$@")
[[ ${#latencies[@]} -eq 0 ]] && latencies=(0.2)

# name | agv run arguments
cases=(
  "ch5-tc1-20ms|--scenario ch5-tc1 --speed 20 --lidar-range 100"
  "ch5-tc2-20ms|--scenario ch5-tc2 --speed 20"
  "ch5-tc3-15ms|--scenario ch5-tc3 --speed 15 --horizon-max 3.0 --execution 0.3"
  "ch6-tc1-variable|--scenario ch6-tc1 --controller variable-speed"
  "ch6-tc2-variable|--scenario ch6-tc2 --controller variable-speed"
  "ch6-tc3-variable|--scenario ch6-tc3 --controller variable-speed"
)
for mode in paused "${latencies[@]}"; do
  for seed in $seeds; do
    for c in "${cases[@]}"; do
      IFS='|' read -r name args <<<"$c"
      [[ -n "$filter" && "$name" != *"$filter"* ]] && continue
      dir="$out/$mode/$name-seed$seed"
      lat=()
      [[ "$mode" != paused ]] && lat=(--latency "$mode")
      echo "== $name, seed $seed, $mode" >&2
      rc=0
      # shellcheck disable=SC2086
      nice -n 10 "$agv" run $args --lidar-seed "$seed" "${lat[@]}" $extra --fmu "$fmu" --out "$dir" >&2 || rc=$?
      # Exit codes 3-8 are outcomes (agv run --help), 1 and 2 errors.
      [[ $rc -eq 1 || $rc -eq 2 || $rc -gt 8 ]] && echo "   run failed (exit $rc)" >&2
    done
  done
done
python3 - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
rows = {}
for mode in sorted(os.listdir(out)):
    for run in sorted(os.listdir(os.path.join(out, mode))):
        p = os.path.join(out, mode, run, "summary.json")
        if not os.path.isfile(p):
            continue
        s = json.load(open(p))
        case, seed = run.rsplit("-seed", 1)
        rows.setdefault((case, mode), []).append((int(seed), s))
print("| case | mode | outcomes over the seeds | missed deadlines | fail-safe steps | mean / max latency [s] | x real time |")
print("|---|---|---|---|---|---|---|")
for (case, mode), runs in sorted(rows.items()):
    runs.sort(key=lambda r: r[0])
    outs = ", ".join(f"{seed}: {s['outcome']}" for seed, s in runs)
    missed = ", ".join(str(s.get("missed_deadlines", 0)) for _, s in runs)
    fs = ", ".join(str(s["failsafe_count"]) for _, s in runs)
    lat = ", ".join("-" if s.get("mean_latency") is None else f"{s['mean_latency']:.3f} / {s['max_latency']:.3f}" for _, s in runs)
    rt = ", ".join(f"{s['real_time_factor']:.1f}" for _, s in runs)
    print(f"| {case} | {mode} | {outs} | {missed} | {fs} | {lat} | {rt} |")
PY
