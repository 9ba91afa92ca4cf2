#!/usr/bin/env bash
# PERCENT (default 5) packet loss both ways for SECONDS (default 5) during hover
# (tests/deploy/hold.yaml, realtime, made SECONDS + 7 s long when that is more than its 12 s) on a
# two-host deployment (default two-host.yaml; another as $2): no safe descent, the loop
# continues; prints misses, holds and the EE RMS.
#   bash tests/deploy/loss.sh [PERCENT] [DEPLOYMENT] [SECONDS]
set -euo pipefail
BENCH=amsysp1 DOMAIN=145
source "$(dirname "$0")/lib.sh"
skip_unless_root
pct="${1:-5}"
deployment="${2:-$root/deploy/deployments/two-host.yaml}"
seconds="${3:-5}"
if ! [[ $seconds =~ ^[0-9]+$ ]] || ((seconds < 1 || seconds > 60)); then
  echo "loss.sh: error: SECONDS: a whole number of seconds, 1..60, got '$seconds'" >&2
  exit 2
fi
bench_up
on_bench "$deployment" "$tmp/dep.yaml"
duration=$((seconds + 7 > 12 ? seconds + 7 : 12))
sed "s/^duration_s: 12\$/duration_s: $duration/" "$root/tests/deploy/hold.yaml" >"$tmp/hold.yaml"
"$launch" --deployment "$tmp/dep.yaml" --scenario "$tmp/hold.yaml" --mode realtime \
  --bin "$bin" --out "$tmp/run" --no-report >"$tmp/launch.log" 2>&1 &
launch_pid=$!
from="" to=""
if wait_for "$tmp/launch.log" "every service reported ok" 30; then
  sleep 1.5
  "$bench" --name "$BENCH" loss "$pct" both
  from="$(mono)"
  sleep "$seconds"
  to="$(mono)"
  "$bench" --name "$BENCH" restore
fi
set +e
wait "$launch_pid"
rc=$?
set -e
check "the run completes (launch.sh exit $rc)" test "$rc" = 0
check "the loss was applied" test -n "$from"
[[ -z $from ]] || check "no safe descent, loop continues" python3 "$root/tests/deploy/run_check.py" loss "$tmp/run" --from-mono "$from" --to-mono "$to"
finish
