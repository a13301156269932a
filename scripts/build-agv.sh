#!/usr/bin/env bash
# Builds the agv CLI in release and prints the path of the binary on the last line of
# stdout (whatever CARGO_TARGET_DIR is). Works from any directory.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
cargo build --release -p controller --bin agv >&2
target_dir="$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')"
echo "$target_dir/release/agv"
