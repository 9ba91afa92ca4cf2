#!/usr/bin/env bash
# A 300 ms link cut in hover and another during a move (tests/deploy/cut.yaml, realtime) on a
# two-host deployment (default deploy/deployments/two-host.yaml; give another as $1): the plant
# holds within 5 periods of the last command and starts the safe descent after its grace time,
# the supervisor on the ground reports the plant lost within 0.5 s by name, the loop resumes by
# itself (commands back within 100 ms of the link, as deploy/bench.sh reports its return), no
# limit violation, the end effector back within 1 cm; prints the figures as a table.
set -euo pipefail
BENCH=amsysc1 DOMAIN=144
source "$(dirname "$0")/lib.sh"
skip_unless_root
deployment="${1:-$root/deploy/deployments/two-host.yaml}"
bench_up
on_bench "$deployment" "$tmp/dep.yaml"
sup_dds="$(python3 "$root/deploy/deployment.py" parse "$tmp/dep.yaml" | sed -n 's/^svc_dds_supervisor=//p')"
watch_health "$BENCH-ground" "$sup_dds" 60 "$tmp/health.log"
"$launch" --deployment "$tmp/dep.yaml" --scenario "$root/tests/deploy/cut.yaml" --mode realtime \
  --bin "$bin" --out "$tmp/run" --no-report >"$tmp/launch.log" 2>&1 &
launch_pid=$!
if wait_for "$tmp/launch.log" "every service reported ok" 30; then
  sleep 2
  "$bench" --name "$BENCH" cut 300 | tee -a "$tmp/cuts.log"
  sleep 3.7
  "$bench" --name "$BENCH" cut 300 | tee -a "$tmp/cuts.log"
fi
set +e
wait "$launch_pid"
rc=$?
set -e
kill "$health_pid" 2>/dev/null || true
check "the run completes (launch.sh exit $rc)" test "$rc" = 0
grep -hE "failsafe|lost|silent|heard again|leaving" "$tmp/run/logs/plant.log" "$tmp/run/logs/supervisor.log" | head -30 || true
check "failsafe, report and recovery" python3 "$root/tests/deploy/run_check.py" cut "$tmp/run" \
  "$tmp/health.log" --links "$tmp/cuts.log"
finish
