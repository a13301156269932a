#!/usr/bin/env bash
# The main job, from a fresh clone: builds the plant FMU and the agv CLI, then
#  1. the closed loop of Chapter 5, test case 1 at 20 m/s (R_LIDAR 100 m): the constant-speed
#     NLMPC drives the plant FMU through the obstacle field to the target, writing
#     results/run/ch5-tc1-20ms-100m/{time_series.csv,summary.json,scenario.json,solves.csv,
#     plans.json,plot.svg,plot.png};
#  2. the open-loop manoeuvre of Table 3.1 (50 s sinusoidal steering, 2 deg at 0.2 Hz, 20 m/s,
#     torque mode with a constant wheel torque) through the FMU importer, writing
#     results/open-loop/{inputs.csv,time_series.csv,plot.svg,plot.png}.
# Usage: scripts/run.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

fmu="$(scripts/build-fmu.sh | tail -n 1)"
agv="$(scripts/build-agv.sh | tail -n 1)"

closed="$root/results/run/ch5-tc1-20ms-100m"
"$agv" run --scenario ch5-tc1 --speed 20 --lidar-range 100 --fmu "$fmu" --out "$closed"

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
echo "open loop:   $out/time_series.csv, $out/plot.png"
echo "closed loop: $closed/summary.json"
echo "plot:        $closed/plot.png"
