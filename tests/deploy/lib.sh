# Shared by the deploy tests (tests/deploy/*.sh): a bench of the test's own (namespaces
# BENCH-vehicle and BENCH-ground, removed again on exit, also after a crash of an earlier run),
# deployments rewritten onto it, and one-line failures.
# Each test sets BENCH (amsys + up to 6 characters, its own) and DOMAIN (141-155) first.
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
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
