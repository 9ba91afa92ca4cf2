#!/usr/bin/env bash
# A two-host deployment (default deploy/deployments/two-host.yaml; another as $1) on the bench in
# realtime, 20 s (deploy/scenarios/hover.yaml): misses under 0.5 % of periods, every service ok
# and never lost, no limit violation. KEEP=1 keeps the run folder (printed at the end).
#   bash tests/deploy/two_host_realtime.sh [DEPLOYMENT]
set -euo pipefail
BENCH=amsysr1 DOMAIN=143
source "$(dirname "$0")/lib.sh"
skip_unless_root
deployment="${1:-$root/deploy/deployments/two-host.yaml}"
bench_up
on_bench "$deployment" "$tmp/two-host.yaml"
check "the 20 s realtime run completes" "$launch" --deployment "$tmp/two-host.yaml" \
  --scenario "$root/deploy/scenarios/hover.yaml" --mode realtime --bin "$bin" --out "$tmp/run" --no-report
check "misses, health and limits" python3 "$root/tests/deploy/run_check.py" realtime "$tmp/run"
if [[ -n ${KEEP:-} ]]; then echo "run folder: $tmp/run"; fi
finish
