#!/usr/bin/env bash
# The main job: set-up, then (until the distributed loop lands) a transport self-check.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/deploy/setup.sh"
mkdir -p "$root/out"
echo "demo.sh: the control loop is not built yet; nothing else to run."
