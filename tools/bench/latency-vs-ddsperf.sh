#!/usr/bin/env bash
# tools/bench/latency-vs-ddsperf.sh: the project's latency beside Cyclone DDS's own ddsperf, in
# one run, on the same cores, rate, payload size and tuning (docs/benchmarks.md, "Loop latency").
#
#   tools/bench/latency-vs-ddsperf.sh [--seconds S] [--rate HZ] [--tuned] [--load]
#                                     [--domain N] [--bin DIR] [--out DIR]
#
# Runs, one after the other: ddsperf ping-pong (Debian's cyclonedds-tools; ping on core 0, pong
# on core 1; ddsperf prints half the round trip, doubled here), amsys-latency ping
# cyclonedds<->cyclonedds and fastdds<->fastdds (same cores), and amsys-latency loop on
# all-cyclonedds.yaml (all-cyclonedds-lowlat.yaml with --tuned); then prints the figures and
# the ratios: ping p50 and p99 / ddsperf's round trip, loop p50 / ddsperf's round-trip p50.
# --tuned: SCHED_FIFO 80 for ddsperf and the pings, the low-latency deployment for the loop, and
# /dev/cpu_dma_latency held at 0 by this script for the whole run (what --no-idle does).
# --load: a CPU hog on each core (stress-ng --cpu 2), started here, bounded by its own timeout
# and stopped by this script on any exit. Exit 0 when every part ran, 1 otherwise, 2 bad usage.
set -uo pipefail
prog=latency-vs-ddsperf.sh
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
die_usage() { echo "$prog: error: $*" >&2; exit 2; }

seconds=10 rate=1000 tuned=0 load=0 domain=139 bin="${AMSYS_BIN:-$root/build/bin}" out=""
while (($#)); do
  case "$1" in
    -h | --help) sed -n '2,17p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --seconds | --rate | --domain | --bin | --out)
      (($# >= 2)) || die_usage "$1 needs a value"
      case "$1" in
        --seconds) seconds="$2" ;; --rate) rate="$2" ;; --domain) domain="$2" ;;
        --bin) bin="$2" ;; --out) out="$2" ;;
      esac
      shift 2 ;;
    --tuned) tuned=1; shift ;;
    --load) load=1; shift ;;
    *) die_usage "unknown argument '$1' (see --help)" ;;
  esac
done
[[ $seconds =~ ^[0-9]+$ ]] && ((seconds >= 1 && seconds <= 600)) || die_usage "--seconds: 1..600, got '$seconds'"
[[ $rate =~ ^[0-9]+$ ]] && ((rate >= 1 && rate <= 20000)) || die_usage "--rate: 1..20000 Hz, got '$rate'"
[[ $domain =~ ^[0-9]+$ ]] && ((domain <= 232)) || die_usage "--domain: 0..232, got '$domain'"
command -v ddsperf >/dev/null || die_usage "ddsperf not found (Debian's cyclonedds-tools; deploy/setup.sh installs it)"
((load == 0)) || command -v stress-ng >/dev/null || die_usage "stress-ng not found (deploy/setup.sh installs it)"
[[ -x $bin/amsys-latency ]] || die_usage "$bin/amsys-latency not found (build it, or give --bin DIR)"
((tuned == 0)) || [[ -w /dev/cpu_dma_latency ]] || die_usage "--tuned needs a writable /dev/cpu_dma_latency (root)"
[[ -n $out ]] || out="$(mktemp -d /tmp/latency-vs-ddsperf-XXXXXX)"
mkdir -p "$out" || die_usage "--out: cannot create $out"

# Everything this script starts in the background is stopped on any exit.
hog="" pong=""
cleanup() {
  [[ -z $hog ]] || { kill -TERM "$hog" 2>/dev/null; wait "$hog" 2>/dev/null; }
  [[ -z $pong ]] || { kill -TERM "$pong" 2>/dev/null; wait "$pong" 2>/dev/null; }
}
trap cleanup EXIT
trap 'exit 130' INT TERM

count=$((seconds * rate))
fifo=() ping_rt=() deployment="$root/deploy/deployments/all-cyclonedds.yaml"
if ((tuned)); then
  exec 3>/dev/cpu_dma_latency && printf '\x00\x00\x00\x00' >&3  # held until this script exits
  fifo=(chrt -f 80) ping_rt=(--realtime --no-idle)
  deployment="$root/deploy/deployments/all-cyclonedds-lowlat.yaml"
fi
if ((load)); then
  # Bounded on its own: the whole run takes about 5 x --seconds plus the start-ups.
  stress-ng --cpu 2 --cpu-method matrixprod --timeout $((6 * seconds + 60))s --quiet &
  hog=$!
  sleep 1
fi

echo "# $(date -u '+%Y-%m-%d %H:%M:%S UTC'), $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), " \
  "cpuidle driver $(cat /sys/devices/system/cpu/cpuidle/current_driver 2>/dev/null || echo '?')" | tee "$out/head.txt"
echo "# ${seconds} s per part at ${rate} Hz; tuned ${tuned}; load ${load}; load average $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$out/head.txt"

# 1. ddsperf ping-pong over loopback, unicast, as the project's Cyclone participants are set up.
cat >"$out/cyclonedds.xml" <<XML
<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>
XML
export CYCLONEDDS_URI="file://$out/cyclonedds.xml"
# The size of the project's ping sample (amsys::dds::LatencyPing: 2 x 8 bytes + a Measurement of
# 88 bytes).
size=104
"${fifo[@]}" taskset -c 1 ddsperf -i "$domain" -D $((seconds + 3)) pong >"$out/ddsperf-pong.txt" 2>&1 &
pong=$!
sleep 0.5
"${fifo[@]}" taskset -c 0 ddsperf -i "$domain" -D $((seconds + 1)) ping "${rate}Hz" size "$size" >"$out/ddsperf-ping.txt" 2>&1
wait "$pong" 2>/dev/null
pong=""
unset CYCLONEDDS_URI

# 2. amsys-latency ping, same cores, rate and tuning.
ok=1
for v in cyclonedds fastdds; do
  "$bin/amsys-latency" --domain "$domain" ping --ping-dds "$v" --pong-dds "$v" --rate "$rate" \
    --count "$count" --ping-cpu 0 --pong-cpu 1 "${ping_rt[@]}" --json "$out/ping-$v.json" \
    --log-level warn >"$out/ping-$v.txt" 2>&1 || ok=0
done

# 3. The five services' loop.
"$bin/amsys-latency" --domain "$domain" loop --deployment "$deployment" --duration "$seconds" \
  --rate "$rate" --json "$out/loop.json" --log-dir "$out/loop-logs" >"$out/loop.txt" 2>&1 || ok=0

echo "# load average after: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$out/head.txt"
python3 - "$out" <<'PY' || ok=0
import json, os, re, sys
out = sys.argv[1]
# ddsperf prints per second: "size S mean M min A 50% P 90% Q 99% R max X cnt N" (half round
# trips in us). The windows are combined by their counts: the p50 (p99) quoted is the
# count-weighted median of the windows' p50s (p99s), doubled to a round trip; the first window
# (discovery) is left out.
rows = []
for line in open(os.path.join(out, "ddsperf-ping.txt")):
    m = re.search(r"size \d+ mean ([\d.]+)us min ([\d.]+)us 50% ([\d.]+)us 90% ([\d.]+)us "
                  r"99% ([\d.]+)us max ([\d.]+)us cnt (\d+)", line)
    if m:
        rows.append([float(x) for x in m.groups()])
rows = rows[1:] if len(rows) > 2 else rows
if not rows:
    sys.exit("no ddsperf figures in ddsperf-ping.txt")
def wmedian(col):
    pairs = sorted((r[col], r[6]) for r in rows)
    half, seen = sum(p[1] for p in pairs) / 2, 0
    for v, n in pairs:
        seen += n
        if seen >= half:
            return v
dp = {"count": int(sum(r[6] for r in rows)), "min": 2 * min(r[1] for r in rows),
      "p50": 2 * wmedian(2), "p90": 2 * wmedian(3), "p99": 2 * wmedian(4),
      "max": 2 * max(r[5] for r in rows)}
print("| what | samples | min µs | p50 µs | p90 µs | p99 µs | max µs |")
print("|---|---|---|---|---|---|---|")
print(f"| ddsperf ping-pong round trip (2 x its half) | {dp['count']} | {dp['min']:.1f} | {dp['p50']:.1f} | "
      f"{dp['p90']:.1f} | {dp['p99']:.1f} | {dp['max']:.1f} |")
pings = {}
for v in ("cyclonedds", "fastdds"):
    p = os.path.join(out, f"ping-{v}.json")
    if os.path.exists(p):
        j = json.load(open(p))
        r = j["rtt_us"]
        pings[v] = r
        print(f"| amsys-latency ping {v} <-> {v} | {j['samples']} | {r['min']:.1f} | {r['p50']:.1f} | "
              f"{r['p90']:.1f} | {r['p99']:.1f} | {r['max']:.1f} |")
loop = None
p = os.path.join(out, "loop.json")
if os.path.exists(p):
    lat = json.load(open(p))["latency"]
    loop = lat["loop"]
    for k in ("loop", "plant_to_estimator", "estimator", "estimator_to_controller", "controller",
              "controller_to_plant"):
        s = lat[k]
        if s["count"]:
            print(f"| amsys-latency loop: {k} | {s['count']} | {s['min_us']:.1f} | {s['p50_us']:.1f} | "
                  f"{s['p90_us']:.1f} | {s['p99_us']:.1f} | {s['max_us']:.1f} |")
    per = lat["periods"]
    wf = lat["periods_without_fresh_command"]
    print(f"\nloop: periods {per}, without a fresh command {wf} ({100 * wf / max(per, 1):.3f} %), "
          f"by {lat['without_fresh_command_by']}, holds {lat['holds']} ({100 * lat['holds'] / max(per, 1):.3f} %), "
          f"plant overruns {lat['overruns']}")
print("\n| ratio | value | goal |")
print("|---|---|---|")
for v, r in pings.items():
    print(f"| ping {v} p50 / ddsperf RTT p50 | {r['p50'] / dp['p50']:.2f} | <= 1.10 |")
    print(f"| ping {v} p99 / ddsperf RTT p99 | {r['p99'] / dp['p99']:.2f} | <= 1.2 |")
if loop and loop["count"]:
    print(f"| loop p50 / ddsperf RTT p50 | {loop['p50_us'] / dp['p50']:.2f} | <= 1.7 (floor 1.5) |")
PY
echo "# files: $out"
((ok)) && exit 0 || exit 1
