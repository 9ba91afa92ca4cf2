#!/usr/bin/env bash
# deploy/bench.sh: a two-host bench on one machine, and network faults on its link.
#
#   deploy/bench.sh [--name NAME] up | down | status
#   deploy/bench.sh [--name NAME] cut MS | loss PERCENT [up|down|both] | multicast drop | restore
#
# up        makes two network namespaces, NAME-vehicle and NAME-ground, joined by a veth pair
#           (NAME-veh in the vehicle, NAME-gnd in the ground namespace) with the link-local
#           addresses 169.254.141.1/24 (vehicle) and 169.254.141.2/24 (ground), loopback up in
#           each, and a 224.0.0.0/4 route on each veth for the vendors' multicast discovery.
#           The vehicle's address has no route of its own (noprefixroute): the bench adds the
#           link's route itself, so that after a cut it comes back only when the link can carry.
#           Idempotent: a complete bench is left alone, a partial one (a crashed run) remade.
# down      removes everything `up` made (namespaces, veths, and with them the nftables tables
#           of the faults); idempotent, also after a crash.
# status    prints the bench's namespaces, addresses and active faults; exit 1 when not up.
# cut MS    takes the link down (ip link set down on the vehicle's veth) for MS milliseconds,
#           then up again, and once the ground's end is up too gives the vehicle back the routes
#           the kernel dropped with the link (the link's own and the multicast route). Prints the
#           wall-clock times the link went down and carried traffic again.
# loss P    drops P percent (0-100, whole) of the packets crossing the link, chosen at random
#           (nftables numgen random), in the direction up (vehicle to ground), down (ground to
#           vehicle) or both (default). Stays until `restore`.
# multicast drop   drops every multicast packet crossing the link (a network without multicast;
#           a host's own multicast still reaches itself). Stays until `restore`.
# restore   removes every fault (the nftables table inet amsys_bench in both namespaces), and
#           ends a cut left half done (link up, routes back).
#
# Faults are rules in an nftables table inet amsys_bench inside each namespace, on the input
# hook of the receiving side: a dropped packet is lost on the wire, not refused to its sender.
# Nothing here touches the machine's own interfaces or its own nftables ruleset. Root is needed.
# Exit 0 on success, 1 when a command fails, 2 on bad usage or without root.
set -euo pipefail

prog=bench.sh
usage() {
  sed -n '2,33p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
  cat <<EOF

Options:
  --name NAME   prefix of everything the bench makes (default: \$AMSYS_BENCH_NAME, else amsys);
                it must start with "amsys" and have at most 11 characters (veth names).
EOF
}
die_usage() {
  echo "$prog: error: $*" >&2
  exit 2
}
fail() {
  echo "$prog: error: $*" >&2
  exit 1
}

name="${AMSYS_BENCH_NAME:-amsys}"
args=()
while (($#)); do
  case "$1" in
    -h | --help) usage; exit 0 ;;
    --name)
      (($# >= 2)) || die_usage "--name needs a value (see --help)"
      name="$2"
      shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
((${#args[@]})) || die_usage "a command is needed: up, down, status, cut, loss, multicast, restore (see --help)"
[[ $name =~ ^amsys[a-z0-9-]{0,6}$ ]] || die_usage "--name: 'amsys' then up to 6 of a-z 0-9 -, got '$name'"
cmd="${args[0]}"
case "$cmd" in
  up | down | status | restore) ((${#args[@]} == 1)) || die_usage "$cmd takes no argument" ;;
  cut)
    ((${#args[@]} == 2)) && [[ ${args[1]} =~ ^[0-9]+$ ]] && ((args[1] > 0 && args[1] <= 600000)) ||
      die_usage "cut MS: a whole number of milliseconds, 1..600000" ;;
  loss)
    ((${#args[@]} >= 2 && ${#args[@]} <= 3)) && [[ ${args[1]} =~ ^[0-9]+$ ]] && ((args[1] <= 100)) ||
      die_usage "loss PERCENT [up|down|both]: a whole percentage 0..100"
    [[ ${args[2]:-both} =~ ^(up|down|both)$ ]] || die_usage "loss: direction up, down or both, got '${args[2]}'" ;;
  multicast)
    ((${#args[@]} == 2)) && [[ ${args[1]} == drop ]] || die_usage "multicast drop (undone by restore)" ;;
  *) die_usage "unknown command '$cmd' (see --help)" ;;
esac
(($(id -u) == 0)) || die_usage "$cmd needs root (network namespaces, veth, nftables); run as root"
command -v ip >/dev/null || fail "ip (iproute2) not found"

ns_v="$name-vehicle" ns_g="$name-ground"
veth_v="$name-veh" veth_g="$name-gnd"
net=169.254.141.0 addr_v=169.254.141.1 addr_g=169.254.141.2 prefix=24
table=amsys_bench

ns_exists() { [[ -e /run/netns/$1 ]]; }

is_up() {
  ns_exists "$ns_v" && ns_exists "$ns_g" &&
    ip -n "$ns_v" -4 -o addr show dev "$veth_v" 2>/dev/null | grep -q " $addr_v/" &&
    ip -n "$ns_g" -4 -o addr show dev "$veth_g" 2>/dev/null | grep -q " $addr_g/"
}

# The vehicle's routes over the link (the kernel drops them when the link goes down), in one
# command, for ip -batch.
vehicle_routes="route replace $net/$prefix dev $veth_v src $addr_v
route replace 224.0.0.0/4 dev $veth_v"

routes() {  # every route over the link: the vehicle's, and the ground's multicast route
  ip -n "$ns_v" -batch - <<<"$vehicle_routes"
  ip -n "$ns_g" route replace 224.0.0.0/4 dev "$veth_g"
}

# The link down for MS ms. When a veth comes up, its far end gets its carrier at once but
# transmits only once the kernel's link watch has run for it (a millisecond or more later): an ARP
# request that the vehicle sent at once was answered into a queue that still dropped everything,
# and the vehicle asked again only after net.ipv4.neigh.*.retrans_time_ms (1 s), its traffic
# held meanwhile (the loop's commands came back about 1.03 s after the link). So the vehicle gets
# its routes back, and sends anything, only once the ground's end is up; until then its sends
# fail as they do while the link is down. The commands go to an ip -batch started beforehand,
# the ground's end is watched by an ip monitor, and the wait is a read that times out: no process
# starts between the cut and its end (each would cost milliseconds on a loaded machine) but a
# look at the ground's end when its event did not come.
cut_link() {  # MS
  local ms="$1" t_down t_up wait_us frac line never mon mon_pid i
  coproc VEH { exec stdbuf -oL ip -o -n "$ns_v" -batch -; }
  exec {mon}< <(exec stdbuf -oL ip -o -n "$ns_g" monitor link)
  mon_pid=$!
  exec {never}<> <(:)
  # shellcheck disable=SC2317  # called by the trap
  end_cut() {
    exec {never}<&- {mon}<&-
    kill "$mon_pid" 2>/dev/null || true
    if [[ -n ${VEH_PID:-} ]]; then
      local veh_in="${VEH[1]}" veh_pid="$VEH_PID"
      exec {veh_in}>&-
      wait "$veh_pid" || true
    fi
  }
  trap 'end_cut; ip -n "$ns_v" link set "$veth_v" up; routes' EXIT  # an interrupted cut ends
  marker() {  # waits until the ip -batch has done everything written to it so far
    echo "link show dev lo" >&"${VEH[1]}"
    IFS= read -r -t 5 line <&"${VEH[0]}" || fail "ip -batch in $ns_v does not answer"
  }
  echo "link set dev $veth_v down" >&"${VEH[1]}"
  marker
  t_down="$EPOCHREALTIME"
  wait_us=$((ms * 1000 - (${EPOCHREALTIME/./} - ${t_down/./})))
  if ((wait_us > 0)); then
    frac="00000$((wait_us % 1000000))"
    read -r -t "$((wait_us / 1000000)).${frac: -6}" -u "$never" _ || true
  fi
  echo "link set dev $veth_v up" >&"${VEH[1]}"
  # The ground's end up (its "state UP" event; a look of its own now and then, in case the
  # monitor started too late for the event).
  for ((i = 0; ; i++)); do
    if IFS= read -r -t 0.01 line <&"$mon"; then
      [[ $line == *"$veth_g"*" state UP "* ]] && break
    elif [[ $(ip -n "$ns_g" -o link show dev "$veth_g") == *" state UP "* ]]; then
      break
    fi
    ((i < 200)) || fail "the ground's end of the link did not come up"
  done
  echo "$vehicle_routes" >&"${VEH[1]}"
  marker
  t_up="$EPOCHREALTIME"
  trap - EXIT
  end_cut
  ip -n "$ns_g" route replace 224.0.0.0/4 dev "$veth_g"
  # Wall-clock times (CLOCK_REALTIME, s since the epoch), for matching with a run's records.
  echo "$prog: link down at $t_down, up at $t_up ($(((${t_up/./} - ${t_down/./}) / 1000)) ms)"
}

bench_down() {
  local n
  for n in "$ns_v" "$ns_g"; do
    if ns_exists "$n"; then ip netns delete "$n"; fi
  done
  # A crash between creating the pair and moving it leaves it in this namespace.
  for n in "$veth_v" "$veth_g"; do
    if ip link show "$n" >/dev/null 2>&1; then ip link delete "$n"; fi
  done
}

bench_up() {
  if is_up; then
    echo "$prog: bench $name already up"
    return 0
  fi
  bench_down
  ip netns add "$ns_v"
  ip netns add "$ns_g"
  ip link add "$veth_v" type veth peer name "$veth_g"
  ip link set "$veth_v" netns "$ns_v"
  ip link set "$veth_g" netns "$ns_g"
  ip -n "$ns_v" addr add "$addr_v/$prefix" dev "$veth_v" noprefixroute
  ip -n "$ns_g" addr add "$addr_g/$prefix" dev "$veth_g"
  ip -n "$ns_v" link set lo up
  ip -n "$ns_g" link set lo up
  ip -n "$ns_v" link set "$veth_v" multicast on up
  ip -n "$ns_g" link set "$veth_g" multicast on up
  routes
  echo "$prog: bench $name up: $ns_v ($veth_v $addr_v) <-> $ns_g ($veth_g $addr_g)"
}

need_up() { is_up || fail "bench $name is not up (deploy/bench.sh${name:+ --name $name} up)"; }
need_nft() { command -v nft >/dev/null || fail "nft (Debian package nftables) not found"; }

# The fault table of one namespace, with an input chain (made when missing).
fault_table() {  # NS
  ip netns exec "$1" nft "add table inet $table"
  ip netns exec "$1" nft "add chain inet $table input { type filter hook input priority -10; policy accept; }"
}

restore() {
  local n
  for n in "$ns_v" "$ns_g"; do
    if ip netns exec "$n" nft list table inet "$table" >/dev/null 2>&1; then
      ip netns exec "$n" nft delete table inet "$table"
    fi
  done
}

status() {
  if ! is_up; then
    echo "$prog: bench $name is not up"
    return 1
  fi
  local n dev
  for n in "$ns_v" "$ns_g"; do
    dev="$veth_v"
    [[ $n == "$ns_g" ]] && dev="$veth_g"
    echo "$n: $(ip -n "$n" -4 -o addr show dev "$dev" | awk '{print $2, $4}'), link $(ip -n "$n" -o link show dev "$dev" | sed -n 's/.*state \([A-Z]*\).*/\1/p')"
    if command -v nft >/dev/null && ip netns exec "$n" nft list table inet "$table" >/dev/null 2>&1; then
      ip netns exec "$n" nft list chain inet "$table" input | sed -n 's/^[[:space:]]*\(.*\(drop\)\)$/  fault: \1/p'
    fi
  done
}

case "$cmd" in
  up) bench_up ;;
  down)
    bench_down
    echo "$prog: bench $name down" ;;
  status) status ;;
  restore)
    need_up
    need_nft
    restore
    ip -n "$ns_v" link set "$veth_v" up
    routes
    echo "$prog: bench $name: faults removed" ;;
  cut)
    need_up
    cut_link "${args[1]}" ;;
  loss)
    need_up
    need_nft
    pct="${args[1]}" dir="${args[2]:-both}"
    # "up" is lost on the way to the ground (dropped at its input), "down" on the way back.
    # Only what came from the other host: a host's own multicast, looped back to it, also
    # arrives "from" its veth.
    targets=()
    [[ $dir == up || $dir == both ]] && targets+=("$ns_g:$veth_g:$addr_v")
    [[ $dir == down || $dir == both ]] && targets+=("$ns_v:$veth_v:$addr_g")
    for t in "${targets[@]}"; do
      IFS=: read -r n dev from <<<"$t"
      fault_table "$n"
      ip netns exec "$n" nft "add rule inet $table input iifname $dev ip saddr $from numgen random mod 100 < $pct counter drop"
    done
    echo "$prog: bench $name: dropping $pct % of packets ($dir)" ;;
  multicast)
    need_up
    need_nft
    for t in "$ns_v:$veth_v:$addr_g" "$ns_g:$veth_g:$addr_v"; do
      IFS=: read -r n dev from <<<"$t"
      fault_table "$n"
      ip netns exec "$n" nft "add rule inet $table input iifname $dev ip saddr $from ip daddr 224.0.0.0/4 counter drop"
    done
    echo "$prog: bench $name: dropping multicast on the link" ;;
esac
