#!/usr/bin/env bash
# Runs each libFuzzer harness of tests/fuzz for RUNS executions, one after another (BENCHMARKS.md,
# "Fuzzing"):
#   [MAX_TOTAL_TIME=SECONDS] bench/fuzz_runs.sh FUZZ_BUILD_DIR RUNS OUT_DIR [HARNESS...]
# FUZZ_BUILD_DIR: configured with clang and -DFOOTFALL_FUZZ=ON. Each harness starts from the
# repository's seeds (tests/fuzz/corpus/<harness>, only read) and grows its corpus in
# OUT_DIR/corpus/<harness>; crashing inputs land in OUT_DIR as <harness>-crash-*, the log in
# OUT_DIR/<harness>.log. MAX_TOTAL_TIME stops each harness after that many seconds if RUNS are not
# done by then. Prints one line per harness: executions, seconds, crash artifacts.
set -euo pipefail
build="$1" runs="$2" out="$3"
shift 3
here="$(cd "$(dirname "$0")/.." && pwd)"
harnesses=("$@")
[[ ${#harnesses[@]} -gt 0 ]] || harnesses=(problem_file plan_reader library_reader gateway_request)
mkdir -p "$out"
for h in "${harnesses[@]}"; do
  mkdir -p "$out/corpus/$h"
  # -timeout: one input over 10 s is a finding too (a hang); -rss_limit_mb: so is an input that
  # makes a reader allocate gigabytes.
  nice "$build/tests/fuzz/${h}_fuzz" -runs="$runs" -max_total_time="${MAX_TOTAL_TIME:-0}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$out/$h-" "$out/corpus/$h" "$here/tests/fuzz/corpus/$h" >"$out/$h.log" 2>&1 || true
  runs_done="$(grep -E '^stat::number_of_executed_units' "$out/$h.log" | tail -n 1 | awk '{print $2}')"
  seconds="$(grep -E '^Done [0-9]+ runs in' "$out/$h.log" | tail -n 1 | awk '{print $5}')"
  crashes="$(find "$out" -maxdepth 1 -name "$h-*" | wc -l)"
  echo "$h: ${runs_done:-?} executions in ${seconds:-?} s; artifacts: $crashes (log: $out/$h.log)"
done
