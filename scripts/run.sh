#!/usr/bin/env bash
# The main job, from a fresh clone: builds the plant FMU and the agv CLI, then runs the
# open-loop manoeuvre of Table 3.1 (50 s sinusoidal steering, 2 deg at 0.2 Hz, 20 m/s,
# torque mode with a constant wheel torque) through the FMU importer, and writes
#   results/open-loop/inputs.csv       the input signal
#   results/open-loop/time_series.csv  time and every plant output, units in the header
#   results/open-loop/plot.svg         trajectory, speed, steering, accelerations, tire loads
# Usage: scripts/run.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

fmu="$(scripts/build-fmu.sh | tail -n 1)"
cargo build --release -p controller --bin agv >&2
target_dir="$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')"
agv="$target_dir/release/agv"

out="$root/results/open-loop"
mkdir -p "$out"
python3 - "$out/inputs.csv" <<'PY'
import math, sys
with open(sys.argv[1], "w") as f:
    f.write("time [s],steering_angle [rad],drive_torque [N.m]\n")
    for k in range(0, 1001):
        t = 0.05 * k
        f.write(f"{t!r},{math.radians(2.0) * math.sin(2 * math.pi * 0.2 * t)!r},560.0\n")
PY
"$agv" fmu simulate "$fmu" --stop-time 50 --step 0.01 --input "$out/inputs.csv" \
    -p use_powertrain=false -p initial_speed=20 -o "$out/time_series.csv"
"$agv" plot "$out/time_series.csv" --inputs "$out/inputs.csv" -o "$out/plot.svg" \
    --title "Open loop: 50 s sinusoidal steering (2 deg, 0.2 Hz) at 20 m/s, 14-DoF plant FMU"
echo "results: $out/time_series.csv"
echo "plot:    $out/plot.svg"
