#!/usr/bin/env bash
# Discovery without multicast: with every multicast packet dropped on the bench link (nftables),
# deploy/deployments/two-host-unicast.yaml (static peers, multicast off) forms the loop (a
# lockstep run of tests/deploy/hold.yaml completes, every step answered), and two-host.yaml
# (multicast discovery) does not: the launcher names the services never reported ok.
set -euo pipefail
BENCH=amsysu1 DOMAIN=146
source "$(dirname "$0")/lib.sh"
skip_unless_root
bench_up
"$bench" --name "$BENCH" multicast drop
on_bench "$root/deploy/deployments/two-host-unicast.yaml" "$tmp/unicast.yaml"
check "unicast: the lockstep run completes with multicast dropped" "$launch" --deployment "$tmp/unicast.yaml" \
  --scenario "$root/tests/deploy/hold.yaml" --mode lockstep --bin "$bin" --out "$tmp/unicast" --no-report
check "unicast: every step recorded" python3 -c "
import json, sys
m = json.load(open('$tmp/unicast/metrics.json'))
print('samples', m['overall']['samples'])
sys.exit(0 if m['overall']['samples'] >= 11990 else 1)"
check "unicast: the services were given their peers" grep -q -- "--dds-peers 169.254.141.1\\\\;169.254.141.2" "$tmp/unicast/logs/controller.cmd"
check "no multicast left the vehicle in the unicast run" bash -c \
  "ip netns exec $BENCH-ground nft list ruleset | grep '224.0.0.0/4 counter packets 0 '"
on_bench "$root/deploy/deployments/two-host.yaml" "$tmp/multicast.yaml"
set +e
"$launch" --deployment "$tmp/multicast.yaml" --scenario "$root/tests/deploy/hold.yaml" --mode realtime \
  --bin "$bin" --out "$tmp/multicast" --no-report --health-timeout 8 --grace 2 >"$tmp/multicast.log" 2>&1
rc=$?
set -e
grep "launch.sh:" "$tmp/multicast.log" | tail -n 5
check "multicast discovery with multicast dropped: the run fails (exit $rc)" test "$rc" = 1
# Seen from the ground host, where the supervisor runs: the vehicle's services never matched
# (and the controller, without estimates, never sent a command); the ground's own are fine.
check "the launcher names the services never matched: plant and estimator" \
  grep -q "never ok: plant lost (not seen yet), estimator lost (not seen yet)" "$tmp/multicast.log"
check "... and not the ground's own" bash -c "! grep 'never ok' '$tmp/multicast.log' | grep -q 'planner\|supervisor'"
finish
