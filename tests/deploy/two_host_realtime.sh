#!/usr/bin/env bash
# deploy/deployments/two-host.yaml on the bench in realtime, 20 s (deploy/scenarios/hover.yaml):
# misses under 0.5 % of periods, every service ok and never lost, no limit violation.
set -euo pipefail
BENCH=amsysr1 DOMAIN=143
source "$(dirname "$0")/lib.sh"
skip_unless_root
bench_up
on_bench "$root/deploy/deployments/two-host.yaml" "$tmp/two-host.yaml"
check "the 20 s realtime run completes" "$launch" --deployment "$tmp/two-host.yaml" \
  --scenario "$root/deploy/scenarios/hover.yaml" --mode realtime --bin "$bin" --out "$tmp/run" --no-report
check "misses, health and limits" python3 "$root/tests/deploy/run_check.py" realtime "$tmp/run"
finish
