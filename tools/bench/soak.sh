#!/usr/bin/env bash
# Soak: the paper scenario's hover and moves (there and back, every 60 s, noise on, no faults)
# looped for --minutes in realtime on a deployment, through deploy/launch.sh. Every --interval
# seconds it samples each process's resident memory, threads and open descriptors; the recorder
# keeps the plant's fault state and the supervisor's health only (a 30-minute run of every topic
# would be gigabytes). At the end tools/bench/soak.py writes DIR/soak.json, DIR/soak.png (RSS,
# threads, descriptors and misses per minute over time) and prints the table.
#   tools/bench/soak.sh [--minutes 30] [--deployment FILE] [--out DIR] [--interval 10]
#                       [--domain 98] [--bin DIR]
# Exit 0 when the run ended cleanly and nothing grew (soak.py says what "grew" means), 1 when
# something grew or a service failed, 2 on bad usage.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
minutes=30
deployment="$root/deploy/deployments/single-host.yaml"
out="${TMPDIR:-/tmp}/amsys-soak"
interval=10
domain=98
bin="${AMSYS_BIN:-$root/build/bin}"
die_usage() { echo "soak.sh: error: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) minutes="${2:?--minutes needs a number}"; shift 2 ;;
    --deployment) deployment="${2:?--deployment needs a file}"; shift 2 ;;
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    --interval) interval="${2:?--interval needs seconds}"; shift 2 ;;
    --domain) domain="${2:?--domain needs a number}"; shift 2 ;;
    --bin) bin="${2:?--bin needs a folder}"; shift 2 ;;
    -h | --help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die_usage "unknown argument '$1' (see --help)" ;;
  esac
done
[[ $minutes =~ ^[0-9]+$ && $minutes -ge 1 && $minutes -le 600 ]] ||
  die_usage "--minutes: a whole number 1-600, got '$minutes'"
[[ $interval =~ ^[0-9]+$ && $interval -ge 1 ]] || die_usage "--interval: whole seconds >= 1, got '$interval'"
[[ $domain =~ ^[0-9]+$ && $domain -le 232 ]] || die_usage "--domain: 0-232, got '$domain'"
[ -f "$deployment" ] || die_usage "--deployment: no file '$deployment'"
[ -x "$bin/amsys-plant" ] || die_usage "$bin/amsys-plant not built (run deploy/setup.sh)"
py=/usr/bin/python3
[ -x "$py" ] || py=python3

rm -rf "$out"
mkdir -p "$out"
scenario="$out/soak-scenario.yaml"
dep="$out/soak-deployment.yaml"
"$py" "$root/tools/bench/soak.py" make --minutes "$minutes" --paper "$root/deploy/scenarios/paper.yaml" \
  --deployment "$deployment" --scenario-out "$scenario" --deployment-out "$dep"

samples="$out/processes.csv"
echo "wall_s,name,pid,rss_kb,threads,fds" >"$samples"
sample() {  # one row per amsys process of this run (its --domain)
  local now pid name
  now="$(date +%s.%N)"
  for pid in $(pgrep -f -- "--domain $domain( |$)" || true); do
    [ -r "/proc/$pid/status" ] || continue
    name="$(tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null | awk '{print $1}')"
    name="${name##*/}"
    [[ $name == amsys-* ]] || continue
    awk -v t="$now" -v n="$name" -v p="$pid" -v f="$(ls "/proc/$pid/fd" 2>/dev/null | wc -l)" \
      '/^VmRSS:/ {r = $2} /^Threads:/ {th = $2} END {if (r != "") printf "%s,%s,%s,%s,%s,%s\n", t, n, p, r, th, f}' \
      "/proc/$pid/status" >>"$samples" 2>/dev/null || true
  done
}

echo "soak.sh: $minutes min of hover and moves on $(basename "$deployment"), domain $domain, into $out"
set +e
"$root/deploy/launch.sh" --deployment "$dep" --scenario "$scenario" --mode realtime \
  --out "$out/run" --domain "$domain" --bin "$bin" --no-report \
  --timeout $((minutes * 60 * 2 + 120)) >"$out/launch.log" 2>&1 &
launcher=$!
trap 'kill -INT "$launcher" 2>/dev/null; wait "$launcher" 2>/dev/null; exit 130' INT TERM
while kill -0 "$launcher" 2>/dev/null; do
  sample
  sleep "$interval"
done
wait "$launcher"
status=$?
trap - INT TERM
set -e
echo "soak.sh: the run ended with exit $status (its log: $out/launch.log)"
"$py" "$root/tools/bench/soak.py" analyse --dir "$out" --run-status "$status" \
  --command "tools/bench/soak.sh --minutes $minutes --deployment $deployment --out $out"
