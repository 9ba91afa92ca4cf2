#!/usr/bin/env bash
# Bad deployment input: an unknown host kind, a namespace that does not exist, an interface or
# address the host does not have, an ssh host that cannot be reached: exit 2 with one line
# naming the service and the field, and nothing started (no run folder).
set -euo pipefail
BENCH=amsysi1 DOMAIN=148
source "$(dirname "$0")/lib.sh"
skip_unless_root
bench_up
base() {  # the controller's host lines as $1
  cat <<YAML
name: bad
domain: $DOMAIN
recorder:
  host: netns:$BENCH-vehicle
services:
  - name: plant
    host: netns:$BENCH-vehicle
  - name: controller
$1
  - name: supervisor
    host: netns:$BENCH-ground
YAML
}
expect_refused() {  # WHAT PATTERN HOST_LINES [ns]
  local what="$1" pattern="$2" out rc prefix=()
  base "$3" >"$tmp/dep.yaml"
  [[ -z ${4:-} ]] || prefix=(ip netns exec "$4")
  set +e
  out="$("${prefix[@]}" "$launch" --deployment "$tmp/dep.yaml" --scenario "$root/tests/deploy/hold.yaml" \
    --bin "$bin" --out "$tmp/run" --no-report 2>&1)"
  rc=$?
  set -e
  echo "$what: $out"
  check "$what: exit 2" test "$rc" = 2
  check "$what: one line naming the service and the field" \
    bash -c '[[ $(wc -l <<<"$1") == 1 && $1 == *"$2"* ]]' _ "$out" "$pattern"
  check "$what: nothing started" bash -c '[[ ! -e $1 && $2 != *started* ]]' _ "$tmp/run" "$out"
}
expect_refused "unknown host kind" "service 'controller': key 'host': unknown host kind" "    host: moon:base"
expect_refused "no such namespace" "service 'controller': key 'host': no network namespace 'amsysi1-nowhere'" \
  "    host: netns:amsysi1-nowhere"
expect_refused "interface not in the namespace" "service 'controller': key 'interface': namespace '$BENCH-ground' has no interface or IPv4 address 'eth7'" \
  "    host: netns:$BENCH-ground
    interface: eth7"
expect_refused "address not on this machine" "service 'controller': key 'interface': this machine has no interface or IPv4 address '169.254.141.77'" \
  "    host: local
    interface: 169.254.141.77"
# The launcher on the vehicle host; nothing listens for ssh on the ground host.
expect_refused "unreachable ssh host" "service 'controller': key 'host': cannot reach root@169.254.141.2 over ssh" \
  "    host: ssh:root@169.254.141.2
    interface: 169.254.141.2
    ssh_port: 2222" "$BENCH-vehicle"
finish
