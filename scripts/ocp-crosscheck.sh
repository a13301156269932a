#!/usr/bin/env bash
# Cross-check of our LGR + SQP solver against CasADi + IPOPT on identical transcribed NLPs.
# Uses the repo-root .venv (created only if missing; casadi/numpy added only if missing).
# Usage: scripts/ocp-crosscheck.sh [repeats]   (default 20)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
repeats="${1:-20}"
venv="$root/.venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
if ! "$venv/bin/python" -c "import casadi, numpy" 2>/dev/null; then
    "$venv/bin/python" -m pip install --quiet casadi numpy
fi
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cd "$root"
cargo run --quiet --release -p controller --example ocp_crosscheck -- --out "$out" --repeats "$repeats"
"$venv/bin/python" "$root/scripts/ocp_crosscheck.py" "$out" "$repeats"
