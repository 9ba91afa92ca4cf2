#!/usr/bin/env bash
# tools/bench/tune_robust.py at a CI size: two candidates from the shipped robust profile. It
# flies the nine runs of its goals, prints their table and writes a profiles file that
# amsys-design reads; bad input exits 2 with one line naming it.
#   tests/control/tune_robust.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src="${1:?source folder}"
build="${2:?build folder}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
tool="$src/tools/bench/tune_robust.py"
fail() { echo "tune_robust.sh: FAIL: $*" >&2; exit 1; }

python3 "$tool" --count 2 --seed 1 --build "$build" --out "$tmp/run" > "$tmp/out.txt" 2>&1 ||
  { cat "$tmp/out.txt"; fail "exit $?"; }
cat "$tmp/out.txt"
grep -q '^start: score [0-9.]*, mean lagged max [0-9.]* cm; smallest phase margins' "$tmp/out.txt" ||
  fail "no start line"
grep -q '^best: score [0-9.]*' "$tmp/out.txt" || fail "no best line"
rows="$(grep -c '^| \(nominal\|heavy\|worn\|drag\|inertia\)' "$tmp/out.txt")"
[ "$rows" -eq 9 ] || fail "$rows rows in the table, expected 9 (3 seeds, 5 vehicles, no lag)"
# Every run flew the whole scenario: no "did not run" row.
! grep -q 'did not run' "$tmp/out.txt" || fail "a run did not run"
[ -s "$tmp/run/best.yaml" ] || fail "no best.yaml"
"$build/bin/amsys-design" --profile robust --config "$tmp/run/best.yaml" > "$tmp/design.json" ||
  fail "amsys-design cannot read best.yaml"

expect_refused() {  # expect_refused PATTERN ARGS...
  local pattern="$1"; shift
  local rc=0
  python3 "$tool" --build "$build" --out "$tmp/bad" "$@" > "$tmp/bad.txt" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] || { cat "$tmp/bad.txt"; fail "exit $rc for $*, expected 2"; }
  grep -q "$pattern" "$tmp/bad.txt" || { cat "$tmp/bad.txt"; fail "no '$pattern' for $*"; }
}
expect_refused "error: --count must be >= 0" --count -1
expect_refused "error: no profile 'nosuch'" --profile nosuch --count 0
expect_refused "error: cannot read the profiles file" --config "$tmp/none.yaml" --count 0
echo "tune_robust.sh: ok"
