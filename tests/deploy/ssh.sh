#!/usr/bin/env bash
# A deployment with the controller and the plant behind a real OpenSSH server: sshd runs inside
# the bench's ground namespace, listening on its veth address only (port 2222), with a host key
# and an authorized key generated into this test's temporary folder; the launcher runs on the
# vehicle host and starts both with `host: ssh:root@169.254.141.2` (their executables and the
# scenario copied over). The lockstep run completes, the logs come back, and so does the plant's
# latency.json, written into its run folder there.
set -euo pipefail
BENCH=amsyss1 DOMAIN=149
source "$(dirname "$0")/lib.sh"
skip_unless_root
sshd=/usr/sbin/sshd
if [[ ! -x $sshd ]] || ! command -v ssh-keygen >/dev/null; then
  echo "SKIPPED: needs OpenSSH (Debian packages openssh-server, openssh-client)"
  exit 0
fi
run_sshd_mark=/run/amsys-test-made-run-sshd
stop_sshd() {
  if [[ -f $tmp/sshd.pid ]]; then kill "$(cat "$tmp/sshd.pid")" 2>/dev/null || true; fi
  # /run/sshd (sshd's privilege separation folder), when a test made it, goes again once no
  # test's sshd needs it (a test of another checkout may run beside this one): the last one out
  # removes it, with the mark the first one left.
  sleep 0.2
  if [[ -f $run_sshd_mark ]] && ! pgrep -f "sshd -f .*/amsyss1.*/sshd_config" >/dev/null; then
    rmdir /run/sshd 2>/dev/null || true
    rm -f "$run_sshd_mark"
  fi
  cleanup
}
trap stop_sshd EXIT
bench_up
addr=169.254.141.2 port=2222
ssh-keygen -q -t ed25519 -N '' -f "$tmp/host_key"
ssh-keygen -q -t ed25519 -N '' -f "$tmp/id"
cp "$tmp/id.pub" "$tmp/authorized_keys"
chmod 600 "$tmp/id" "$tmp/host_key" "$tmp/authorized_keys"
echo "[$addr]:$port $(cut -d' ' -f1,2 "$tmp/host_key.pub")" >"$tmp/known_hosts"
cat >"$tmp/sshd_config" <<CFG
Port $port
ListenAddress $addr
HostKey $tmp/host_key
AuthorizedKeysFile $tmp/authorized_keys
PidFile $tmp/sshd.pid
PermitRootLogin prohibit-password
PasswordAuthentication no
KbdInteractiveAuthentication no
UsePAM no
StrictModes no
X11Forwarding no
AllowTcpForwarding no
Subsystem sftp /usr/lib/openssh/sftp-server
CFG
if [[ ! -d /run/sshd ]]; then mkdir -p /run/sshd && : >"$run_sshd_mark"; fi
ip netns exec "$BENCH-ground" "$sshd" -f "$tmp/sshd_config" -E "$tmp/sshd.log"
wait_for "$tmp/sshd.log" "Server listening" 10 || true
check "sshd listens on the ground host's veth address only" bash -c \
  "ip netns exec $BENCH-ground ss -ltn | grep -q '$addr:$port' && ! ss -ltn | grep -q ':$port '"

cat >"$tmp/dep.yaml" <<YAML
name: ssh-plant-controller
domain: $DOMAIN
dds: cyclonedds
recorder:
  interface: $BENCH-veh
services:
  - name: plant
    host: ssh:root@$addr
    interface: $addr
    ssh_port: $port
    ssh_key: $tmp/id
    ssh_known_hosts: $tmp/known_hosts
  - name: estimator
    interface: $BENCH-veh
  - name: planner
    interface: $BENCH-veh
  - name: controller
    dds: fastdds
    host: ssh:root@$addr
    interface: $addr
    ssh_port: $port
    ssh_key: $tmp/id
    ssh_known_hosts: $tmp/known_hosts
  - name: supervisor
    interface: $BENCH-veh
YAML
check "the run with the plant and the controller over ssh completes" logged "$tmp/launch.log" \
  ip netns exec "$BENCH-vehicle" "$launch" --deployment "$tmp/dep.yaml" \
  --scenario "$root/tests/deploy/hold.yaml" --mode lockstep --bin "$bin" --out "$tmp/run" --no-report
grep "launch.sh:" "$tmp/launch.log" | tail -n 4
check "the controller ran on the ssh host" grep -q "ssh root@$addr" "$tmp/run/logs/controller.cmd"
check "its output was streamed with the [controller] prefix" grep -q "^\[controller\] .*amsys-controller" "$tmp/launch.log"
check "its log came back into the run folder" grep -q "amsys-controller" "$tmp/run/logs/controller.remote.log"
check "every step recorded" python3 -c "
import json, sys
m = json.load(open('$tmp/run/metrics.json'))
sys.exit(0 if m['overall']['samples'] >= 11990 else 1)"
check "the plant wrote its latency.json into its run folder on the ssh host" \
  grep -q -- "--latency-out /tmp/amsys-[^ ]*-plant/latency.json" "$tmp/run/logs/plant.cmd"
check "and it came back into the run folder, a count for every period" python3 -c "
import json, sys
l = json.load(open('$tmp/run/latency.json'))
sys.exit(0 if l['periods'] >= 11990 and l['loop']['count'] == l['periods'] else 1)"
remote_dirs="$(grep -oh "/tmp/amsys-[^ /]*-\(plant\|controller\)/" "$tmp/run/logs/"{plant,controller}.cmd | sort -u)"
check "the remote run folders were removed" bash -c "[[ -n '$remote_dirs' ]] && ! ls -d $(echo $remote_dirs) 2>/dev/null"
finish
