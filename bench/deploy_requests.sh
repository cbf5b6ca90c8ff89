# Sourced by bench/deploy_scaling.sh and bench/deploy_netns_scaling.sh (issue 16 item 6).

# submit_requests WORK TAG REQUESTS CONCURRENT PROBLEM [COMMAND PREFIX...]: REQUESTS `footfall plan`
# requests of PROBLEM, CONCURRENT at a time, each run as PREFIX... footfall plan ...; sets elapsed
# (seconds of wall time).
submit_requests() {
  local work=$1 tag=$2 requests=$3 concurrent=$4 problem=$5
  shift 5
  local start end batch i clients
  start=$(date +%s.%N)
  for ((batch = 0; batch < requests; batch += concurrent)); do
    clients=()
    for ((i = batch; i < batch + concurrent && i < requests; i++)); do
      "$@" build/gateway/footfall plan --problem "$problem" --out "$work/plan-$tag-$i.json" --quiet \
        >"$work/client-$tag-$i.log" 2>&1 &
      clients+=($!)
    done
    for i in "${clients[@]}"; do wait "$i"; done
  done
  end=$(date +%s.%N)
  elapsed=$(awk -v s="$start" -v e="$end" 'BEGIN { printf "%.3f", e - s }')
}

# report_rate LABEL COUNT REQUESTS: one line with the wall time, requests per minute and, from the
# second call on, the efficiency against the first call's rate per COUNT (kept in base_rate).
report_rate() {
  local label=$1 count=$2 requests=$3
  awk -v l="$label" -v n="$count" -v r="$requests" -v t="$elapsed" -v b="${base_rate:-0}" 'BEGIN {
    rate = r / t * 60
    printf "%s %d: %d requests in %.1f s, %.1f requests/min", l, n, r, t, rate
    if (b > 0) printf ", efficiency %.2f", rate / (n * b)
    printf "\n" }'
  [ -n "${base_rate:-}" ] || base_rate=$(awk -v r="$requests" -v t="$elapsed" 'BEGIN { print r / t * 60 }')
}

# wait_for_lines FILE PATTERN COUNT: waits until FILE has COUNT lines matching PATTERN (grep -E); fails
# after 60 s (e.g. a discovery-server client that never joined, docs/deployment.md).
wait_for_lines() {
  local file=$1 pattern=$2 count=$3 tries=0
  until [ "$(grep -cE "$pattern" "$file" || true)" -ge "$count" ]; do
    tries=$((tries + 1))
    if [ "$tries" -gt 300 ]; then
      echo "no $count lines matching '$pattern' in $file within 60 s" >&2
      return 1
    fi
    sleep 0.2
  done
}
