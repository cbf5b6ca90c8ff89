#!/usr/bin/env bash
# Requests per minute against planner count (issue 16 item 6): the local deployment
# (deploy/local.yaml, footfall-launch) with FOOTFALL_PLANNERS = 1 ... PLANNERS_MAX, each run
# answering REQUESTS requests of PROBLEM, CONCURRENT clients at a time. Prints one line per planner
# count: wall time, requests per minute, and the efficiency against the one-planner rate (rate /
# (planners x rate with one)). Results: BENCHMARKS.md, "Deployment".
#   bench/deploy_scaling.sh [PLANNERS_MAX] [REQUESTS] [CONCURRENT] [PROBLEM]
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/deploy_requests.sh
max=${1:-$(nproc)}
requests=${2:-6}
concurrent=${3:-3}
problem=${4:-tests/fixtures/hopper_hop_euler.yaml}
work=$(mktemp -d /tmp/footfall_deploy_scaling.XXXXXX)
export FOOTFALL_DOMAIN=${FOOTFALL_DOMAIN:-208}
launcher=""
cleanup() { [ -z "$launcher" ] || { kill -TERM "$launcher" 2>/dev/null; wait "$launcher" 2>/dev/null || true; }; rm -rf "$work"; }
trap cleanup EXIT
for planners in $(seq 1 "$max"); do
  FOOTFALL_PLANNERS=$planners FOOTFALL_STATE="$work/state-$planners" \
    build/bin/footfall-launch deploy/local.yaml >"$work/launch-$planners.log" 2>&1 &
  launcher=$!
  wait_for_lines "$work/launch-$planners.log" '^gateway +\| .* joined' "$planners"  # the active one's view
  submit_requests "$work" "$planners" "$requests" "$concurrent" "$problem"
  kill -TERM "$launcher"; wait "$launcher" || true; launcher=""
  report_rate planners "$planners" "$requests"
done
