# Shared by the deploy tests (tests/deploy/*.sh): a bench of the test's own (namespaces
# BENCH-vehicle and BENCH-ground, removed again on exit, also after a crash of an earlier run),
# deployments rewritten onto it, and one-line failures.
# Each test sets BENCH (amsys + 2 characters, its own) and DOMAIN (141-155) first; four
# characters of the checkout's path are added to BENCH, so that two checkouts on one machine can
# run the deploy tests at the same time (each bench is a network of its own, so the domains do
# not meet).
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BENCH="$BENCH$(printf '%s' "$root" | md5sum | cut -c1-4)"
bin="${AMSYS_BIN:-$root/build/bin}"
bench="$root/deploy/bench.sh"
launch="$root/deploy/launch.sh"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/$BENCH.XXXXXX")"
failures=0

cleanup() {
  "$bench" --name "$BENCH" down >/dev/null 2>&1 || true
  [[ -n ${KEEP:-} ]] || rm -rf "$tmp"
}
trap cleanup EXIT

skip_unless_root() {
  if (($(id -u) != 0)) || ! command -v nft >/dev/null; then
    echo "SKIPPED: needs root and nftables (network namespaces, veth, nftables)"
    exit 0
  fi
}

check() {  # DESCRIPTION COMMAND...: runs COMMAND, counts a failure when it fails
  local what="$1"
  shift
  if "$@"; then
    echo "ok: $what"
  else
    echo "FAIL: $what"
    failures=$((failures + 1))
  fi
}

bench_up() {
  "$bench" --name "$BENCH" down >/dev/null
  "$bench" --name "$BENCH" up
}

# A shipped deployment moved onto this test's bench and domain: DEPLOYMENT OUT.
on_bench() {
  sed -e "s/netns:amsys-/netns:$BENCH-/" -e "s/^domain: .*/domain: $DOMAIN/" "$1" >"$2"
}

finish() {
  if ((failures)); then
    echo "$failures check(s) failed; files in $tmp"
    KEEP=1
    exit 1
  fi
  echo "all checks passed"
}

mono() { python3 -c 'import time; print(f"{time.monotonic():.6f}")'; }

# The supervisor's health samples as a host sees them, each line "MONOTONIC_S JSON", into FILE,
# in the background (its pid in health_pid): NS VENDOR SECONDS FILE [--dds-peers P].
watch_health() {
  local ns="$1" dds="$2" secs="$3" file="$4"
  shift 4
  local itf
  itf="$(ip -n "$ns" -4 -o addr show | awk '$2 != "lo" {split($4, a, "/"); print a[1]; exit}')"
  ip netns exec "$ns" "$bin/amsys-topic" echo health --json --timeout "$secs" --dds "$dds" \
    --domain "$DOMAIN" --dds-interface "$itf" --log-level warn "$@" </dev/null 2>/dev/null |
    python3 -u -c 'import sys, time
for line in sys.stdin:
    print(f"{time.monotonic():.6f} {line}", end="", flush=True)' >"$file" &
  health_pid=$!
}

# Waits up to SECONDS for PATTERN in FILE; 0 when it appeared.
wait_for() {  # FILE PATTERN SECONDS
  local end=$((SECONDS + $3))
  while ((SECONDS < end)); do
    grep -q -- "$2" "$1" 2>/dev/null && return 0
    sleep 0.1
  done
  return 1
}

logged() {  # FILE COMMAND...: runs COMMAND with its output into FILE (for check)
  local file="$1"
  shift
  "$@" >"$file" 2>&1
}
