#!/usr/bin/env bash
# Requests per minute over namespace hosts (issue 16 item 6; root, iproute2): host a runs
# deploy/hosts/gateway-host.yaml (discovery server, gateway, warm-start service), hosts b1..bN
# deploy/hosts/planner-host.yaml with one planner each, joined through a bridge in a by veth links
# (198.18.17.0/24, namespaces fft16s-<pid>-*); for N = 1 ... HOSTS_MAX, REQUESTS requests of PROBLEM,
# CONCURRENT at a time, submitted on a. Same output as bench/deploy_scaling.sh.
#   bench/deploy_netns_scaling.sh [HOSTS_MAX] [REQUESTS] [CONCURRENT] [PROBLEM]
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/deploy_requests.sh
max=${1:-2}
requests=${2:-6}
concurrent=${3:-3}
problem=${4:-tests/fixtures/hopper_hop_euler.yaml}
work=$(mktemp -d /tmp/footfall_deploy_netns_scaling.XXXXXX)
id=$$
a=fft16s-$id-a
export FOOTFALL_DOMAIN=${FOOTFALL_DOMAIN:-214} FOOTFALL_PROFILE=discovery-server FOOTFALL_DISCOVERY_SERVER=198.18.17.1
pids=()
namespaces=("$a")
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  for ns in "${namespaces[@]}"; do ip netns delete "$ns" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
ip netns add "$a"
ip -n "$a" link set lo up
ip -n "$a" link add fft16br type bridge
ip -n "$a" addr add 198.18.17.1/24 dev fft16br
ip -n "$a" link set fft16br up
for h in $(seq 1 "$max"); do
  ns=fft16s-$id-b$h
  namespaces+=("$ns")
  ip netns add "$ns"
  ip -n "$ns" link set lo up
  ip -n "$a" link add "fft16to$h" type veth peer name fft16b netns "$ns"
  ip -n "$a" link set "fft16to$h" master fft16br up
  ip -n "$ns" addr add "198.18.17.$((h + 1))/24" dev fft16b
  ip -n "$ns" link set fft16b up
done
FOOTFALL_INTERFACE=198.18.17.1 FOOTFALL_STATE="$work/a" ip netns exec "$a" \
  build/bin/footfall-launch deploy/hosts/gateway-host.yaml >"$work/a.log" 2>&1 &
pids+=($!)
for hosts in $(seq 1 "$max"); do
  ns=fft16s-$id-b$hosts
  FOOTFALL_INTERFACE="198.18.17.$((hosts + 1))" FOOTFALL_HOST="b$hosts" FOOTFALL_PLANNERS=1 ip netns exec "$ns" \
    build/bin/footfall-launch deploy/hosts/planner-host.yaml >"$work/b$hosts.log" 2>&1 &
  pids+=($!)
  wait_for_lines "$work/a.log" 'worker b[0-9]+-planner-1 joined' "$hosts"
  submit_requests "$work" "$hosts" "$requests" "$concurrent" "$problem" \
    env FOOTFALL_INTERFACE=198.18.17.1 ip netns exec "$a"
  report_rate "planner hosts" "$hosts" "$requests"
done
