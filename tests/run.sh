#!/usr/bin/env bash
# Runs the whole test suite: set-up (packages + build), then ctest. Exit code = the suite's.
# With CI set, the unit-test labels (model, control, util) run a second time under ASan + UBSan,
# but for the tests of command-line tools (TOOL in amsys_add_gtest), which are not built there.
#   tests/run.sh                 everything, in build/
#   tests/run.sh -L model        ctest arguments are passed through
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/deploy/setup.sh"
status=0
ctest --test-dir "$root/build" --output-on-failure --parallel "${AMSYS_TEST_JOBS:-2}" \
  --timeout 600 "$@" || status=$?
if [ -n "${CI:-}" ]; then
  "$root/deploy/setup.sh" --sanitize --target amsys_unit_tests
  ctest --test-dir "$root/build-asan" --output-on-failure --parallel "${AMSYS_TEST_JOBS:-2}" \
    --timeout 900 -L "${AMSYS_SANITIZE_LABELS:-model|control|util}" || status=$?
fi
exit "$status"
