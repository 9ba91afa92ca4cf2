#!/usr/bin/env bash
# The paper scenario in lockstep on the bench: plant and estimator on the vehicle host, planner,
# controller and supervisor on the ground host; the recorded metrics bit-identical to amsys-sim's.
# Assignments of vendors to (plant, estimator, controller), e.g. "fastdds,fastdds,fastdds"
# (default: all Fast DDS, and the mixed assignment of two-host-mixed-vendor.yaml); all 8:
#   tests/deploy/two_host_lockstep.sh all
set -euo pipefail
BENCH=amsysl1 DOMAIN=142
source "$(dirname "$0")/lib.sh"
skip_unless_root
assignments=(fastdds,fastdds,fastdds cyclonedds,cyclonedds,fastdds)
if [[ ${1:-} == all ]]; then
  assignments=()
  for p in fastdds cyclonedds; do for e in fastdds cyclonedds; do for c in fastdds cyclonedds; do
    assignments+=("$p,$e,$c")
  done; done; done
elif (($#)); then
  assignments=("$@")
fi
bench_up
scenario="$root/deploy/scenarios/paper.yaml"
"$bin/amsys-sim" --quiet --scenario "$scenario" --out "$tmp/sim" >/dev/null
for a in "${assignments[@]}"; do
  IFS=, read -r p e c <<<"$a"
  on_bench "$root/deploy/deployments/two-host.yaml" "$tmp/dep.yaml"
  python3 - "$tmp/dep.yaml" "$p" "$e" "$c" <<'PY'
import sys
path, p, e, c = sys.argv[1:]
text = open(path).read()
for name, vendor in (("plant", p), ("estimator", e), ("controller", c)):
    text = text.replace(f"  - name: {name}\n", f"  - name: {name}\n    dds: {vendor}\n")
text = text.replace("recorder:\n", f"recorder:\n  dds: {p}\n")
open(path, "w").write(text)
PY
  start=$SECONDS
  check "$a: the lockstep run completes" logged "$tmp/launch-$a.log" "$launch" --deployment "$tmp/dep.yaml" \
    --scenario "$scenario" --mode lockstep --bin "$bin" --out "$tmp/run-$a" --no-report
  echo "$a: $((SECONDS - start)) s"
  check "$a: metrics = amsys-sim" python3 "$root/tests/deploy/run_check.py" metrics "$tmp/sim/metrics.json" "$tmp/run-$a/metrics.json"
done
finish
