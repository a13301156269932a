#!/usr/bin/env bash
# The fmpy check of the FMU: sets up the venv (fmpy 0.3.32), builds and packs the FMU, and runs
# scripts/fmpy-check.py (validation, default run, scripted run writing results/fmpy/*.csv).
# Exits non-zero on any problem. Works from any directory; extra arguments go to fmpy-check.py.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
python="$("$root/scripts/setup-venv.sh" | tail -n 1)"
fmu="$("$root/scripts/build-fmu.sh" | tail -n 1)"
"$python" "$root/scripts/fmpy-check.py" --fmu "$fmu" "$@"
