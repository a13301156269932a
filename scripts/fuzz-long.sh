#!/usr/bin/env bash
# A long fuzzing campaign over the fuzz targets of tests/tests/fuzz_*.rs (the normal
# `cargo test` runs each with a CI-sized number of cases). Each target runs with
# FUZZ_CASES cases (sequences for the FMI call fuzzer) and prints its tally and wall time.
#
# Usage: scripts/fuzz-long.sh [CASES] [TARGET ...]
#   CASES   cases per target (default 1000000)
#   TARGET  file:test, e.g. fuzz_fmi_calls:fuzz_fmi_call_sequences (default: all of them)
# A failure prints proptest's minimal failing input; keep it as a regression test.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cases="${1:-1000000}"
shift || true
targets=("$@")
if [[ ${#targets[@]} -eq 0 ]]; then
    targets=(
        fuzz_fmi_calls:fuzz_fmi_call_sequences
        fuzz_parsers:fuzz_input_csv
        fuzz_parsers:fuzz_scenario_toml
        fuzz_parsers:fuzz_model_description
        fuzz_archive:fuzz_fmu_archives
    )
fi

cd "$root"
files=()
for t in "${targets[@]}"; do files+=(--test "${t%%:*}"); done
nice -n 10 cargo test --release -p agv-tests "${files[@]}" --no-run >&2

# The whole output of each target goes to target/fuzz-long/<test>.log; the summary here.
logs="$root/target/fuzz-long"
mkdir -p "$logs"
status=0
for t in "${targets[@]}"; do
    file="${t%%:*}"
    name="${t#*:}"
    start=$(date +%s)
    rc=0
    FUZZ_CASES="$cases" nice -n 10 cargo test --release -q -p agv-tests --test "$file" "$name" -- --exact --nocapture \
        >"$logs/$name.log" 2>&1 || rc=$?
    end=$(date +%s)
    grep -E "cases,|sequences,|accepted an|fmi2Fatal|minimal failing|test result" "$logs/$name.log" | sort | uniq -c | head -20
    echo "$t: FUZZ_CASES=$cases, exit $rc, $((end - start)) s wall (log: $logs/$name.log)"
    [[ $rc -eq 0 ]] || status=1
done
exit $status
