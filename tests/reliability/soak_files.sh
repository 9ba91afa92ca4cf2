#!/usr/bin/env bash
# tools/bench/soak.sh without its 30 minutes: the looped scenario that soak.py makes flies in
# amsys-sim (2 minutes: no divergence, no limit violation, every move's goal reached), the
# deployment it makes reads as the launcher reads it, with the recorder kept to the two topics,
# and soak.sh refuses bad usage with exit 2 and one line.
#   tests/reliability/soak_files.sh SOURCE_DIR BIN_DIR
set -euo pipefail
root="$1"
bin="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
[ -x "$py" ] || py=python3
fail=0
check() {  # DESCRIPTION CONDITION...
  local what="$1"
  shift
  if "$@"; then echo "ok: $what"; else echo "FAILED: $what"; fail=1; fi
}
"$py" "$root/tools/bench/soak.py" make --minutes 2 --paper "$root/deploy/scenarios/paper.yaml" \
  --deployment "$root/deploy/deployments/single-host.yaml" --scenario-out "$tmp/s.yaml" \
  --deployment-out "$tmp/d.yaml"
"$bin/amsys-sim" --scenario "$tmp/s.yaml" --out "$tmp/sim" --quiet >"$tmp/sim.log" 2>&1
check "the looped scenario flies 2 minutes in amsys-sim" "$py" -c "
import json, sys
m = json.load(open('$tmp/sim/metrics.json'))
goals = m['goals']
ok = (not m['diverged'] and m['limit_violation_steps'] == 0 and m['simulated_s'] >= 119.9
      and len(goals) == 4 and all(g['max_error_from_3s_after_m'] < 0.01 for g in goals))
print(len(goals), 'goals', [round(g['max_error_from_3s_after_m'], 4) for g in goals])
sys.exit(0 if ok else 1)"
"$py" "$root/deploy/deployment.py" parse "$tmp/d.yaml" >"$tmp/parsed" 2>&1
check "the deployment reads as the launcher reads it" grep -q "dep_name=soak-single-host" "$tmp/parsed"
check "its recorder keeps health and the fault state only" \
  grep -q -- '--topics health,plant_fault_state --no-sim-layout' "$tmp/parsed"
set +e
"$root/tools/bench/soak.sh" --minutes 0 --bin "$bin" >"$tmp/out" 2>"$tmp/err"
status=$?
set -e
check "--minutes 0: exit 2" test "$status" -eq 2
check "--minutes 0: one line naming the flag" \
  bash -c "[ \$(wc -l <'$tmp/err') -eq 1 ] && grep -q 'soak.sh: error: --minutes' '$tmp/err'"
exit "$fail"
