#!/usr/bin/env bash
# The main job: set-up (packages + build), then the paper scenario distributed over DDS on the
# single-host deployment (five services + recorder), then the report.
#   deploy/demo.sh            realtime, 70 s of plant time on the wall clock
#   deploy/demo.sh --fast     lockstep: deterministic, as fast as the loop runs
#   deploy/demo.sh --deployment deploy/deployments/mixed-vendor.yaml
#   deploy/demo.sh --secure   with DDS Security on (docs/security.md): makes out/keystore from
#                             deploy/security/policy.yaml if needed (kept between runs)
# Results: out/demo/ (CSV per topic and in the simulator's layout, metrics.json, figures,
# summary.md) and out/demo-sim/ (the same scenario in one process with amsys-sim, to compare).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode=realtime
secure=0
deployment="$root/deploy/deployments/single-host.yaml"
while [ $# -gt 0 ]; do
  case "$1" in
    --fast) mode=lockstep ;;
    --deployment) deployment="$2"; shift ;;
    --secure) secure=1 ;;
    -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "demo.sh: error: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
"$root/deploy/setup.sh"
bin="$root/build/bin"
scenario="$root/deploy/scenarios/paper.yaml"
out="$root/out/demo"
mkdir -p "$root/out"
rm -rf "$out"
security=()
if [ "$secure" -eq 1 ]; then
  # Idempotent: an existing keystore is kept (amsys-security --rotate or --force renews it).
  "$bin/amsys-security" --policy "$root/deploy/security/policy.yaml" --keystore "$root/out/keystore" \
    > "$root/out/keystore.log" || { cat "$root/out/keystore.log"; exit 1; }
  security=(--security "$root/out/keystore")
fi
echo "demo.sh: paper scenario, $mode, $(basename "$deployment")$([ "$secure" -eq 1 ] && echo ", DDS Security on (keystore out/keystore)")"
status=0
"$root/deploy/launch.sh" --deployment "$deployment" --scenario "$scenario" --mode "$mode" \
  --out "$out" --bin "$bin" "${security[@]}" || status=$?
"$bin/amsys-sim" --quiet --scenario "$scenario" --out "$root/out/demo-sim" > /dev/null
"$bin/amsys-report" "$root/out/demo-sim" > /dev/null || true
python3 - "$out/metrics.json" "$root/out/demo-sim/metrics.json" <<'PY'
import json, sys
def show(label, path):
    try:
        m = json.load(open(path))
    except (OSError, ValueError) as e:
        print(f"{label}: no metrics ({e})"); return
    o = m.get("overall", {})
    rms, mx = o.get("ee_position_rms_m"), o.get("ee_position_max_m")
    fmt = lambda v: f"{v*1000:.2f} mm" if isinstance(v, (int, float)) else "n/a"
    print(f"{label}: diverged={m.get('diverged')}  end-effector error RMS {fmt(rms)}, "
          f"max {fmt(mx)}  limit violations {m.get('limit_violation_steps')}  "
          f"recoveries (under 1 cm) {[r.get('under_1cm_s') for r in m.get('recovery', [])]}")
show("distributed", sys.argv[1])
show("in-process ", sys.argv[2])
PY
echo "demo.sh: report in $out/summary.md and $out/*.png (in-process run: out/demo-sim/)"
exit "$status"
