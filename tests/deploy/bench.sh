#!/usr/bin/env bash
# deploy/bench.sh: up and down idempotent, nothing left behind (namespaces, veths, nftables
# tables), a crashed run's leftovers cleaned, the fault verbs, and refusal without root.
set -euo pipefail
BENCH=amsysb1 DOMAIN=141
source "$(dirname "$0")/lib.sh"
skip_unless_root

leftovers() {  # prints whatever of the bench exists
  ip netns list | grep -o "^$BENCH-[a-z]*" || true
  ip -o link show | grep -o "$BENCH-[a-z]*" || true
  nft list tables | grep amsys_bench || true
}
none_left() { [[ -z $(leftovers) ]]; }
v=(ip netns exec "$BENCH-vehicle")

"$bench" --name "$BENCH" down >/dev/null
check "up makes both namespaces with their addresses" "$bench" --name "$BENCH" up
check "up again is a no-op" bash -c "'$bench' --name $BENCH up | grep -q 'already up'"
check "status says both ends" bash -c "'$bench' --name $BENCH status | grep -c '169.254.141.[12]/24, link UP' | grep -qx 2"
check "a multicast route on each veth" bash -c "ip -n $BENCH-vehicle route | grep -q '^224.0.0.0/4 dev $BENCH-veh' && ip -n $BENCH-ground route | grep -q '^224.0.0.0/4 dev $BENCH-gnd'"
check "the machine's own namespace got nothing" bash -c "! ip -o link show | grep -q $BENCH- && ! ip -4 -o addr | grep -q 169.254.141."

# Faults: rules appear and go; a cut takes the link down for its time and restores the routes.
"$bench" --name "$BENCH" loss 5 up >/dev/null
check "loss up: a rule on the ground side only" bash -c "ip netns exec $BENCH-ground nft list ruleset | grep -q 'numgen random mod 100 < 5' && ! ip netns exec $BENCH-vehicle nft list ruleset | grep -q numgen"
"$bench" --name "$BENCH" loss 20 >/dev/null
"$bench" --name "$BENCH" multicast drop >/dev/null
check "loss both and multicast drop on both sides" bash -c "ip netns exec $BENCH-vehicle nft list ruleset | grep -q 'mod 100 < 20' && ip netns exec $BENCH-vehicle nft list ruleset | grep -q '224.0.0.0/4'"
"$bench" --name "$BENCH" restore >/dev/null
check "restore removes every rule" bash -c "[[ -z \$(ip netns exec $BENCH-vehicle nft list ruleset; ip netns exec $BENCH-ground nft list ruleset) ]]"
"$bench" --name "$BENCH" cut 400 >"$tmp/cut.out" &
sleep 0.2
check "during a cut the link is down" bash -c "ip -n $BENCH-ground -o link show $BENCH-gnd | grep -q 'NO-CARRIER\|state DOWN\|LOWERLAYERDOWN'"
wait
check "after a cut the link is up with its routes" bash -c "ip -n $BENCH-vehicle -o link show $BENCH-veh | grep -q 'state UP' && ip -n $BENCH-vehicle route | grep -q '^224.0.0.0/4' && ip -n $BENCH-vehicle route | grep -q '^169.254.141.0/24 dev $BENCH-veh'"
cut_ms="$(sed -n 's/.*link down at .*(\([0-9]*\) ms)$/\1/p' "$tmp/cut.out")"
check "the cut lasted at least its 400 ms and under 450 ($cut_ms ms)" test "${cut_ms:-0}" -ge 400 -a "${cut_ms:-0}" -lt 450
check "nothing of the cut still runs" bash -c "! pgrep -f 'ip -o -n $BENCH-(vehicle -batch|ground monitor)' >/dev/null"

"$bench" --name "$BENCH" loss 10 >/dev/null
check "down removes everything" "$bench" --name "$BENCH" down
check "nothing left after down" none_left
check "down again is a no-op" "$bench" --name "$BENCH" down

# A crashed run: a veth pair left in this namespace and one namespace of two.
ip link add "$BENCH-veh" type veth peer name "$BENCH-gnd"
ip netns add "$BENCH-ground"
check "up after a crash remakes the bench" bash -c "'$bench' --name $BENCH up | grep -q ' up:'"
"$bench" --name "$BENCH" down >/dev/null
check "nothing left after down (crash case)" none_left

# Without root: one line, exit 2, nothing made.
if command -v setpriv >/dev/null; then
  set +e
  out="$(setpriv --reuid=65534 --regid=65534 --clear-groups "$bench" --name "$BENCH" up 2>&1)"
  rc=$?
  set -e
  check "without root: exit 2" test "$rc" = 2
  check "without root: one line saying so" bash -c "[[ \$(wc -l <<<'$out') == 1 && '$out' == *root* ]]"
  check "without root: nothing made" none_left
fi
set +e
"$bench" --name "$BENCH" cut abc 2>/dev/null
check "bad usage: exit 2" test $? = 2
set -e
finish
