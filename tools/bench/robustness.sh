#!/usr/bin/env bash
# Runs amsys-sim on a set of scenarios with fixed gains and prints one Markdown table of outcomes:
# divergence, limit violations, end-effector RMS and max, the slowest return within 1 cm after an
# event. "holds": no divergence, no limit violation, back within 1 cm within 2 s of every event. Two runs at a time (one per core). Extra arguments go to every amsys-sim run, so the same
# table can be made with unmodelled dynamics, e.g. --rotor-lag 25,50 --loop-delay 5.
#   tools/bench/robustness.sh [--profile NAME] [--out DIR] [--build DIR] [SCENARIO ...] [-- SIM ARGS]
#   (default scenarios: deploy/scenarios/paper.yaml and deploy/scenarios/held-out/*.yaml)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
profile=tuned
out="${TMPDIR:-/tmp}/amsys-robustness"
build="$root/build"
scenarios=()
sim_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --profile) profile="${2:?--profile needs a name}"; shift 2 ;;
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    --build) build="${2:?--build needs a folder}"; shift 2 ;;
    -h|--help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; sim_args=("$@"); break ;;
    -*) echo "robustness.sh: error: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) [ -f "$1" ] || { echo "robustness.sh: error: no scenario file '$1'" >&2; exit 2; }
       scenarios+=("$1"); shift ;;
  esac
done
sim="$build/bin/amsys-sim"
[ -x "$sim" ] || { echo "robustness.sh: error: $sim not built (run deploy/setup.sh)" >&2; exit 2; }
if [ "${#scenarios[@]}" -eq 0 ]; then
  scenarios=("$root/deploy/scenarios/paper.yaml" "$root"/deploy/scenarios/held-out/*.yaml)
fi
mkdir -p "$out"

run_one() {
  local file="$1" name
  name="$(basename "$file" .yaml)"
  "$sim" --scenario "$file" --profile "$profile" --out "$out/$name" --quiet "${sim_args[@]}" \
    > "$out/$name.log" 2>&1 || true
}
pids=()
for f in "${scenarios[@]}"; do
  run_one "$f" &
  pids+=($!)
  if [ "${#pids[@]}" -ge 2 ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
wait

echo "profile $profile; amsys-sim ${sim_args[*]:-(no extra arguments)}"
echo
python3 - "$out" "${scenarios[@]}" <<'EOF'
import json, os, sys
out = sys.argv[1]
print("| scenario | outcome | limit violations | EE RMS | EE max | slowest back within 1 cm |")
print("|---|---|---|---|---|---|")
for f in sys.argv[2:]:
    name = os.path.basename(f)[:-5]
    path = os.path.join(out, name, "metrics.json")
    if not os.path.exists(path):
        print(f"| {name} | did not run (see {out}/{name}.log) | | | | |")
        continue
    m = json.load(open(path))
    o = m["overall"]
    back = [r["under_1cm_s"] for r in m.get("recovery", [])]
    never = [r["event"] for r in m.get("recovery", []) if r["under_1cm_s"] is None]
    slow = "never after " + ", ".join(never) if never else (f"{max(back):.2f} s" if back else "-")
    if m["diverged"]:
        outcome = f"DIVERGED at {m['diverged_at_s']:.2f} s"
    elif m["limit_violation_steps"] > 0 or never or (back and max(back) > 2.0):
        outcome = "stays up, fails the criteria"
    else:
        outcome = "holds"
    print(f"| {name} | {outcome} | {m['limit_violation_steps']} | "
          f"{o['ee_position_rms_m'] * 1e3:.2f} mm | {o['ee_position_max_m'] * 1e2:.2f} cm | {slow} |")
EOF
