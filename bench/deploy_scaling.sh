#!/usr/bin/env bash
# Requests per minute against planner count (issue 16 item 6): the local deployment
# (deploy/local.yaml, footfall-launch) with FOOTFALL_PLANNERS = 1 ... PLANNERS_MAX, each run
# answering REQUESTS requests of PROBLEM, CONCURRENT clients at a time. Prints one line per planner
# count: wall time, requests per minute, and the efficiency against the one-planner rate (rate /
# (planners x rate with one)). Results: BENCHMARKS.md, "Deployment".
#   bench/deploy_scaling.sh [PLANNERS_MAX] [REQUESTS] [CONCURRENT] [PROBLEM]
set -euo pipefail
cd "$(dirname "$0")/.."
max=${1:-$(nproc)}
requests=${2:-6}
concurrent=${3:-3}
problem=${4:-examples/hopper_hop.yaml}
work=$(mktemp -d /tmp/footfall_deploy_scaling.XXXXXX)
export FOOTFALL_DOMAIN=${FOOTFALL_DOMAIN:-208}
launcher=""
cleanup() { [ -z "$launcher" ] || { kill -TERM "$launcher" 2>/dev/null; wait "$launcher" 2>/dev/null || true; }; rm -rf "$work"; }
trap cleanup EXIT
base=""
for planners in $(seq 1 "$max"); do
  FOOTFALL_PLANNERS=$planners FOOTFALL_STATE="$work/state-$planners" \
    build/bin/footfall-launch deploy/local.yaml >"$work/launch-$planners.log" 2>&1 &
  launcher=$!
  until [ "$(grep -c 'joined' "$work/launch-$planners.log" || true)" -ge "$planners" ]; do sleep 0.2; done
  start=$(date +%s.%N)
  for ((batch = 0; batch < requests; batch += concurrent)); do
    pids=()
    for ((i = batch; i < batch + concurrent && i < requests; i++)); do
      build/gateway/footfall plan --problem "$problem" --out "$work/plan-$planners-$i.json" --quiet \
        >"$work/client-$planners-$i.log" 2>&1 &
      pids+=($!)
    done
    for p in "${pids[@]}"; do wait "$p"; done
  done
  end=$(date +%s.%N)
  kill -TERM "$launcher"; wait "$launcher" || true; launcher=""
  python3 - "$planners" "$requests" "$start" "$end" "${base:-0}" <<'PY'
import sys
planners, requests, start, end, base = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
rate = requests / (end - start) * 60
eff = "" if base == 0 else f", efficiency {rate / (planners * base):.2f}"
print(f"planners {planners}: {requests} requests in {end - start:.1f} s, {rate:.1f} requests/min{eff}")
PY
  [ -n "$base" ] || base=$(python3 -c "print($requests / ($end - $start) * 60)")
done
