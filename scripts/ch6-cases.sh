#!/usr/bin/env bash
# Chapter 6 of the thesis in closed loop with the plant FMU in pedal mode (powertrain, brake,
# PI speed controller): test cases 1 and 2 with the variable-speed NLMPC and, for comparison,
# the constant-speed one (Ch. 5 formulation, T_e = 0.5 s, the same PI at 20 m/s), and test
# case 3 with the variable-speed NLMPC. Writes results/ch6/<case>-seed<N>/ and prints the
# table with the thesis's outcome next to ours.
# Usage: scripts/ch6-cases.sh [case-name-filter]
# Environment: AGV_CH6_SEEDS lists the LIDAR seeds (default "1"; "1 2 3 4 5" for the seed
# study), AGV_RUN_ARGS adds arguments to every run, AGV_CH6_OUT replaces results/ch6.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
fmu="$(scripts/build-fmu.sh | tail -n 1)"
agv="$(scripts/build-agv.sh | tail -n 1)"
out="${AGV_CH6_OUT:-$root/results/ch6}"
extra="${AGV_RUN_ARGS:-}"
seeds="${AGV_CH6_SEEDS:-1}"
mkdir -p "$out"
filter="${1:-}"

# name | expected (thesis) | agv run arguments
cases=(
  "tc1-variable|success, ~7 % earlier, peak ~22 m/s|--scenario ch6-tc1 --controller variable-speed"
  "tc1-constant|success|--scenario ch6-tc1 --controller constant-speed"
  "tc2-variable|success, slows to ~10 m/s|--scenario ch6-tc2 --controller variable-speed"
  "tc2-constant|collision after 11.5 s|--scenario ch6-tc2 --controller constant-speed"
  "tc3-variable|success, ~20 m/s|--scenario ch6-tc3 --controller variable-speed"
)
for seed in $seeds; do
  for c in "${cases[@]}"; do
    IFS='|' read -r name expected args <<<"$c"
    [[ -n "$filter" && "$name" != *"$filter"* ]] && continue
    dir="$out/$name-seed$seed"
    echo "== $name, LIDAR seed $seed (thesis: $expected)" >&2
    rc=0
    # shellcheck disable=SC2086
    "$agv" run $args --lidar-seed "$seed" $extra --fmu "$fmu" --out "$dir" >&2 || rc=$?
    # Exit codes 3-8 are outcomes (agv run --help), 1 and 2 errors.
    [[ $rc -eq 1 || $rc -eq 2 || $rc -gt 8 ]] && echo "   run failed (exit $rc)" >&2
    echo "$expected" > "$dir/expected.txt"
  done
done
python3 - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
print("| case | thesis | ours | T_total [s] | U min / max [m/s] | min rear F_z plant / predicted [N] | T_p min / max [s] | min clearance [m] | OCPs | median / p95 / max solve [ms] | within 0.5 s | fail-safe | x real time |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for name in sorted(os.listdir(out)):
    p = os.path.join(out, name, "summary.json")
    if not os.path.isfile(p):
        continue
    s = json.load(open(p))
    exp = open(os.path.join(out, name, "expected.txt")).read().strip()
    t = s["time_to_target"]
    pred = s.get("min_predicted_rear_load")
    hor = (s.get("min_horizon"), s.get("max_horizon"))
    solves = os.path.join(out, name, "solves.csv")
    ms = [float(l.rsplit(",", 1)[1]) for l in open(solves).read().splitlines()[1:]] if os.path.isfile(solves) else []
    within = f"{100 * sum(m <= 500 for m in ms) / len(ms):.0f} %" if ms else "-"
    print(f"| {name} | {exp} | {s['outcome']} ({s['ended_by']}) | {t if t is not None else '-'} | {s['min_speed']:.1f} / {s['max_speed']:.1f} | "
          f"{s['min_rear_tire_load']:.0f} / {pred:.0f} |" if pred is not None else f"| {name} | {exp} | {s['outcome']} ({s['ended_by']}) | {t if t is not None else '-'} | {s['min_speed']:.1f} / {s['max_speed']:.1f} | {s['min_rear_tire_load']:.0f} / - |", end="")
    print(f" {hor[0]:.2f} / {hor[1]:.2f} |" if hor[0] is not None else " - |", end="")
    print(f" {s['min_clearance']:.2f} | {s['ocp_count']} | {s['median_solve_ms']:.1f} / {s['p95_solve_ms']:.1f} / {s['max_solve_ms']:.1f} | {within} | {s['failsafe_count']} | {s['real_time_factor']:.1f} |")
PY
