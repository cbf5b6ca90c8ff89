#!/usr/bin/env bash
# CITO solve times with and without the endgame (BENCHMARKS.md, "MPCC correctness"):
#   bench/cito_endgame_times.sh BUILD_DIR RUNS STRATEGY EXAMPLE...
# For each example and --endgame off|on: the median wall time of RUNS solves, the status, the
# cost, the natural residual of the check, and the endgame's own NLP time.
set -euo pipefail
build="$1" runs="$2" strategy="$3"
shift 3
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
for example in "$@"; do
  for endgame in off on; do
    for ((k = 0; k < runs; ++k)); do
      "$build/planners/solve/footfall-solve" --problem "$example" --out "$out/p$k.json" --strategy "$strategy" \
        --endgame "$endgame" --quiet 2>/dev/null || true
    done
    python3 - "$example" "$strategy" "$endgame" "$out" "$runs" <<'PY'
import json, statistics, sys
example, strategy, endgame, out, runs = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5])
plans = [json.load(open(f"{out}/p{k}.json")) for k in range(runs)]
t = statistics.median(p["solve_time_s"] for p in plans)
e = statistics.median(p.get("endgame_time_s", 0.0) for p in plans)
p = plans[0]
print(f"| {example.split('/')[-1]} | {strategy} | {endgame} | {t:.3f} | {e:.3f} | {p['status']} | "
      f"{'valid' if p['valid'] else 'NOT valid'} | {p['cost']:.6g} | {p['complementarity_residual']:.1e} |")
PY
  done
done
