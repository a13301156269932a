#!/usr/bin/env bash
# Creates the Python virtual environment `.venv` at the repository root (if missing) and
# installs the pinned FMI checking tools into it (fmpy 0.3.32, numpy). Idempotent.
# Usage: scripts/setup-venv.sh            (works from any directory)
# Prints the path of the venv's python on the last line of stdout.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/.venv"
fmpy_version="0.3.32"

if [[ ! -x "$venv/bin/python" ]]; then
    python3 -m venv "$venv" >&2
fi

# Install only when the pinned versions are not already present: no network access on
# re-runs.
if ! "$venv/bin/python" - "$fmpy_version" <<'PY' >/dev/null 2>&1
import sys
from importlib.metadata import version
import numpy  # noqa: F401
assert version("fmpy") == sys.argv[1]
PY
then
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
        "fmpy==$fmpy_version" numpy >&2
fi

echo "$venv/bin/python"
