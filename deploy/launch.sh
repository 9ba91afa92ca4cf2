#!/usr/bin/env bash
# deploy/launch.sh: runs a scenario on a deployment of the five services.
#
#   deploy/launch.sh --scenario deploy/scenarios/paper.yaml [--deployment FILE] [--mode realtime|lockstep]
#                    [--out DIR] [--domain N] [--bin DIR] [--log-level L] [--health-timeout S]
#                    [--grace S] [--timeout S] [--no-report] [--keep-going]
#                    [--security KEYSTORE]
#
# Starts amsys-record into DIR, then every service of the deployment file (its host, vendor, CPU
# core, DDS interface and extra arguments; hosts local, netns:NAME or ssh:USER@ADDRESS), each
# one's output streamed with a "[name] " prefix and kept in DIR/logs/NAME.log; waits until the
# supervisor reports every service ok on
# amsys/health; waits for the end of the scenario (the `ends_with` service, the supervisor,
# exits by itself) or Ctrl-C; stops everything (SIGTERM, then SIGKILL after --grace seconds);
# runs amsys-report DIR (which adds the plant's loop latency, DIR/latency.json, to metrics.json).
# Exit 0 when every service ran and stopped cleanly, 1 when one failed,
# 2 on bad usage or a bad deployment file, 130 after Ctrl-C.
set -uo pipefail

prog=launch.sh
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

usage() {
  sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
  cat <<EOF

Options:
  --deployment FILE   deployment file (default: deploy/deployments/single-host.yaml)
  --scenario FILE     scenario file (required), passed to every service that takes --scenario
  --mode MODE         realtime (default) or lockstep
  --out DIR           run folder (default: out/<deployment>-<mode>-<date>)
  --domain N          DDS domain (default: the deployment's, else 0)
  --bin DIR           where the executables are (default: \$AMSYS_BIN, else build/bin)
  --log-level L       passed to every executable (default: info)
  --health-timeout S  seconds to wait for every service to be reported ok (default: 20; 0: skip)
  --grace S           seconds between SIGTERM and SIGKILL when stopping (default: 5)
  --timeout S         give up on a run that has not ended after S seconds of wall time
                      (default: realtime 2 x duration + 60, lockstep 10 x duration + 120)
  --no-report         do not run amsys-report at the end
  --keep-going        a service (or the recorder) that ends early does not end the run: it is
                      reported, and the run goes on until the ends_with service exits with 0,
                      Ctrl-C or --timeout (the reliability campaign kills services on purpose)
  --security KEYSTORE DDS Security on: every process gets --security KEYSTORE (a keystore made by
                      amsys-security; default: the deployment's security.keystore, else none)
EOF
}

die_usage() {
  echo "$prog: error: $*" >&2
  exit 2
}
say() { echo "$prog: $*" >&2; }

deployment="$root/deploy/deployments/single-host.yaml"
scenario="" mode="realtime" out="" domain_flag="" bin="${AMSYS_BIN:-$root/build/bin}"
log_level="info" health_timeout=20 grace=5 max_wall="" report=1 keep_going=0 security_flag=""
while (($#)); do
  case "$1" in
    -h | --help) usage; exit 0 ;;
    --deployment | --scenario | --mode | --out | --domain | --bin | --log-level | --health-timeout | --grace | --timeout | --security)
      (($# >= 2)) || die_usage "$1 needs a value (see --help)"
      case "$1" in
        --deployment) deployment="$2" ;;
        --scenario) scenario="$2" ;;
        --mode) mode="$2" ;;
        --out) out="$2" ;;
        --domain) domain_flag="$2" ;;
        --bin) bin="$2" ;;
        --log-level) log_level="$2" ;;
        --health-timeout) health_timeout="$2" ;;
        --grace) grace="$2" ;;
        --timeout) max_wall="$2" ;;
        --security) security_flag="$2" ;;
      esac
      shift 2 ;;
    --no-report) report=0; shift ;;
    --keep-going) keep_going=1; shift ;;
    *) die_usage "unknown argument '$1' (see --help)" ;;
  esac
done

# --- check everything before starting anything -------------------------------------------------
[[ -n $scenario ]] || die_usage "--scenario FILE is required"
[[ -f $scenario ]] || die_usage "--scenario: no such file: $scenario"
[[ $mode == realtime || $mode == lockstep ]] || die_usage "--mode: realtime or lockstep, got '$mode'"
[[ $health_timeout =~ ^[0-9]+$ ]] || die_usage "--health-timeout: whole seconds, got '$health_timeout'"
[[ $grace =~ ^[0-9]+$ ]] || die_usage "--grace: whole seconds, got '$grace'"
[[ -z $max_wall || $max_wall =~ ^[0-9]+$ ]] || die_usage "--timeout: whole seconds, got '$max_wall'"
[[ -f $deployment ]] || die_usage "--deployment: no such file: $deployment"
command -v python3 >/dev/null || die_usage "python3 is needed to read the deployment file"
parsed="$(python3 "$root/deploy/deployment.py" parse "$deployment")" || exit 2
eval "$parsed"
domain="${domain_flag:-$dep_domain}"
[[ $domain =~ ^[0-9]+$ ]] && ((domain <= 232)) || die_usage "--domain: 0..232, got '$domain'"
scenario="$(cd "$(dirname "$scenario")" && pwd)/$(basename "$scenario")"
# DDS Security: the flag, else the deployment's keystore (relative to the checkout).
keystore="${security_flag:-$dep_keystore}"
security_args=()
if [[ -n $keystore ]]; then
  [[ -n $security_flag || $keystore == /* ]] || keystore="$root/$keystore"
  [[ -d $keystore ]] || die_usage "security keystore $keystore: no such folder (make one with amsys-security, docs/security.md)"
  keystore="$(cd "$keystore" && pwd)"
  security_args=(--security "$keystore")
fi
duration="$(sed -n 's/^duration_s:[[:space:]]*\([0-9.eE+-]*\).*/\1/p' "$scenario" | head -n 1)"
[[ -n $duration ]] || die_usage "$scenario: no top-level duration_s"
duration_s="$(printf '%.0f' "$duration")"
if [[ -z $max_wall ]]; then
  if [[ $mode == realtime ]]; then max_wall=$((2 * duration_s + 60)); else max_wall=$((10 * duration_s + 120)); fi
fi
cores="$(nproc)"

exe_path() { if [[ $1 == */* ]]; then echo "$1"; else echo "$bin/$1"; fi; }
for tool in amsys-record amsys-topic; do
  [[ -x $bin/$tool ]] || die_usage "$bin/$tool not found (build it, or give --bin DIR)"
done
((report == 0)) || [[ -x $bin/amsys-report ]] || die_usage "$bin/amsys-report not found (or --no-report)"
for n in "${dep_services[@]}"; do
  v="${n//-/_}"
  exe="svc_exe_$v" core="svc_core_$v" kind="svc_${v}_kind" rbin="svc_${v}_remote_bin"
  if [[ ${!kind} != ssh || -z ${!rbin} ]]; then
    [[ -x $(exe_path "${!exe}") ]] || die_usage "service '$n': $(exe_path "${!exe}") not found or not executable"
  fi
  if [[ ${!kind} != ssh && -n ${!core} ]] && ((${!core} >= cores)); then
    die_usage "service '$n': core ${!core}, but this machine has cores 0..$((cores - 1))"
  fi
done
[[ -z $rec_core ]] || ((rec_core < cores)) || die_usage "recorder: core $rec_core, but this machine has cores 0..$((cores - 1))"

# An ssh host: reachable and logged in without a question (BatchMode), checked before anything
# starts. ssh_cmd NAME prints nothing; it fills the array ssh_base with the ssh command line.
ssh_base=()
ssh_cmd() {
  local v="${1//-/_}" port key known target
  port="svc_${v}_ssh_port" key="svc_${v}_ssh_key" known="svc_${v}_ssh_known_hosts" target="svc_${v}_ssh"
  ssh_base=(ssh -o BatchMode=yes -o ConnectTimeout=5 -o ServerAliveInterval=1 -o ServerAliveCountMax=5
    -o LogLevel=ERROR -p "${!port}")
  [[ -z ${!key} ]] || ssh_base+=(-i "${!key}")
  [[ -z ${!known} ]] || ssh_base+=(-o UserKnownHostsFile="${!known}" -o StrictHostKeyChecking=yes)
  ssh_base+=("${!target}")
}
scp_cmd() {  # NAME: fills scp_base alike
  local v="${1//-/_}" port key known
  port="svc_${v}_ssh_port" key="svc_${v}_ssh_key" known="svc_${v}_ssh_known_hosts"
  scp_base=(scp -q -o BatchMode=yes -o ConnectTimeout=5 -o LogLevel=ERROR -P "${!port}")
  [[ -z ${!key} ]] || scp_base+=(-i "${!key}")
  [[ -z ${!known} ]] || scp_base+=(-o UserKnownHostsFile="${!known}" -o StrictHostKeyChecking=yes)
}
run_id="$(date +%Y%m%d-%H%M%S)-$$"
for n in "${dep_services[@]}"; do
  v="${n//-/_}"
  kind="svc_${v}_kind" target="svc_${v}_ssh" itf="svc_${v}_interface"
  [[ ${!kind} == ssh ]] || continue
  command -v ssh >/dev/null || die_usage "service '$n': key 'host': ssh (openssh-client) not found"
  ssh_cmd "$n"
  # The interface must be one of the remote host's own (name or IPv4 address).
  if ! err="$("${ssh_base[@]}" "ip -4 -o addr show | awk '{print \$2; split(\$4, a, \"/\"); print a[1]}'" </dev/null 2>&1)"; then
    die_usage "service '$n': key 'host': cannot reach ${!target} over ssh: $(echo "$err" | tail -n 1)"
  fi
  grep -qx -- "${!itf}" <<<"$err" || die_usage "service '$n': key 'interface': ${!target} has no interface or IPv4 address '${!itf}'"
done

[[ -n $out ]] || out="$root/out/$dep_name-$mode-$(date +%Y%m%d-%H%M%S)"
mkdir -p "$out/logs" || die_usage "--out: cannot create $out"
cp "$deployment" "$out/deployment.yaml"
cp "$scenario" "$out/scenario.yaml"

# --- running -------------------------------------------------------------------------------------
declare -A pid=() status=()
order=()  # start order: the recorder first, then the services as listed
failed=0 interrupted=0
trap 'interrupted=1' INT TERM

prefixed() {  # NAME: copies stdin to DIR/logs/NAME.log and to stdout with a "[NAME] " prefix
  tee -a "$out/logs/$1.log" | sed -u "s/^/[$1] /"
}

# Where NAME runs: "local", "netns" or "ssh" (the recorder is "record").
host_kind() {
  local v="svc_${1//-/_}_kind"
  [[ $1 == record ]] && v=rec_kind
  echo "${!v}"
}

start() {  # NAME CORE COMMAND...
  local name="$1" core="$2" kind ns
  shift 2
  local cmd=("$@")
  [[ -z $core ]] || cmd=(taskset -c "$core" "${cmd[@]}")
  kind="$(host_kind "$name")"
  if [[ $kind == netns ]]; then
    ns="svc_${name//-/_}_ns"
    [[ $name == record ]] && ns=rec_ns
    cmd=(ip netns exec "${!ns}" "${cmd[@]}")
  elif [[ $kind == ssh ]]; then
    start_ssh "$name" "${cmd[@]}"
    return
  fi
  printf '%q ' "${cmd[@]}" >"$out/logs/$name.cmd"
  echo >>"$out/logs/$name.cmd"
  "${cmd[@]}" </dev/null > >(prefixed "$name") 2>&1 &
  pid[$name]=$!
  order+=("$name")
}

# A service on an ssh host: its run folder there is /tmp/amsys-RUN-NAME, with the scenario
# (and, without remote_bin, the executable) copied in; the service's output goes to NAME.log
# there and is streamed back through ssh; its pid is in NAME.pid there, for stop_remote. A file
# the service is told to write into DIR (the plant's latency.json) is written into that folder
# and brought back into DIR with the log.
declare -A remote_dir=() remote_files=()
start_ssh() {  # NAME COMMAND...
  local name="$1" v="${1//-/_}" i word quoted=""
  shift
  local cmd=("$@") rbin="svc_${v}_remote_bin" target="svc_${v}_ssh" exe="svc_exe_$v"
  local dir="/tmp/amsys-$run_id-$name"
  remote_dir[$name]="$dir"
  ssh_cmd "$name"
  scp_cmd "$name"
  "${ssh_base[@]}" "mkdir -p $dir" </dev/null
  local copies=("$scenario")
  [[ -n ${!rbin} ]] || copies+=("$(exe_path "${!exe}")")
  "${scp_base[@]}" "${copies[@]}" "${!target}:$dir/" </dev/null || say "$name: copying to ${!target}:$dir failed"
  for ((i = 0; i < ${#cmd[@]}; i++)); do
    word="${cmd[i]}"
    [[ $word == "$scenario" ]] && word="$dir/$(basename "$scenario")"
    if [[ $word == "$out"/* ]]; then
      remote_files[$name]+="${word#"$out"/} "
      word="$dir/${word#"$out"/}"
    fi
    if [[ $word == "$(exe_path "${!exe}")" ]]; then
      if [[ -n ${!rbin} ]]; then word="${!rbin}/$(basename "${!exe}")"; else word="$dir/$(basename "${!exe}")"; fi
    fi
    quoted+="$(printf '%q' "$word") "
  done
  printf '%s\n' "ssh ${!target}: $quoted" >"$out/logs/$name.cmd"
  "${ssh_base[@]}" "cd $dir && : >$name.log && { $quoted >$name.log 2>&1 </dev/null & p=\$!; echo \$p >$name.pid; tail -n +1 --pid=\$p -f $name.log; wait \$p; }" \
    </dev/null > >(prefixed "$name") 2>&1 &
  pid[$name]=$!
  order+=("$name")
}

signal() {  # SIGNAL NAME: to the process, or over ssh to the remote service
  if [[ $(host_kind "$2") == ssh ]]; then
    ssh_cmd "$2"
    "${ssh_base[@]}" "kill -$1 \$(cat ${remote_dir[$2]}/$2.pid) 2>/dev/null" </dev/null 2>/dev/null
  else
    kill "-$1" "${pid[$2]}" 2>/dev/null
  fi
}

fetch_remote_logs() {  # the remote services' own logs into DIR/logs/NAME.remote.log, their files
  local n target f
  for n in "${!remote_dir[@]}"; do
    target="svc_${n//-/_}_ssh"
    scp_cmd "$n"
    for f in ${remote_files[$n]:-}; do
      if "${scp_base[@]}" "${!target}:${remote_dir[$n]}/$f" "$out/$f" </dev/null 2>/dev/null; then
        say "$n: $f from ${!target} in $out/$f"
      else
        say "$n: could not bring back ${!target}:${remote_dir[$n]}/$f"
      fi
    done
    if "${scp_base[@]}" "${!target}:${remote_dir[$n]}/$n.log" "$out/logs/$n.remote.log" </dev/null; then
      say "$n: log from ${!target} in $out/logs/$n.remote.log"
      ssh_cmd "$n"
      "${ssh_base[@]}" "rm -rf ${remote_dir[$n]}" </dev/null || true
    else
      say "$n: could not bring back ${!target}:${remote_dir[$n]}/$n.log"
    fi
  done
}

running() { [[ -z ${status[$1]:-} ]] && kill -0 "${pid[$1]}" 2>/dev/null; }

reap() {  # NAME: records the exit status of a process that has ended
  [[ -n ${status[$1]:-} ]] && return
  wait "${pid[$1]}"
  status[$1]=$?
}

stop_all() {  # SIGTERM to everything still running (services first, the recorder last), then SIGKILL
  local n i services=()
  for ((i = ${#order[@]} - 1; i >= 0; i--)); do
    n="${order[i]}"
    [[ $n == record ]] && continue
    services+=("$n")
    running "$n" && signal TERM "$n"
  done
  ((${#services[@]} == 0)) || wait_stopped "${services[@]}"
  if [[ -n ${pid[record]:-} ]]; then
    running record && signal TERM record
    wait_stopped record
  fi
}

wait_stopped() {  # NAMES...: waits up to --grace seconds, then SIGKILLs what is left
  local end=$((SECONDS + grace)) n any
  while :; do
    any=0
    for n in "$@"; do
      if running "$n"; then any=1; else reap "$n"; fi
    done
    ((any)) || return 0
    ((SECONDS < end)) || break
    sleep 0.1
  done
  for n in "$@"; do
    if running "$n"; then
      say "$n did not stop within $grace s of SIGTERM: SIGKILL"
      signal KILL "$n"
      [[ $(host_kind "$n") != ssh ]] || kill -KILL "${pid[$n]}" 2>/dev/null
      reap "$n"
      status[$n]="killed"
      failed=1
    fi
  done
}

# A process that ended on its own: fine only when it exited with 0.
declare -A reported=()
check_ended() {  # NAME -> 0 if still running
  running "$1" && return 0
  reap "$1"
  if [[ ${status[$1]} != 0 && -z ${reported[$1]:-} ]]; then
    say "$1 failed (exit status ${status[$1]}); see $out/logs/$1.log"
    reported[$1]=1
    ((keep_going)) && return 1  # counted at the end; the run goes on
    failed=1
  fi
  return 1
}

say "deployment $dep_name ($deployment), $mode mode, domain $domain, scenario $scenario ($duration s)"
say "run folder: $out"
[[ -z $keystore ]] || say "DDS Security on: keystore $keystore"

# The controller profile, for metrics.json: the controller's --profile argument, else its default
# as its --help states it.
controller_profile=""
if [[ -n ${svc_exe_controller:-} ]]; then
  controller_profile="$(timeout -k 1 5 "$(exe_path "$svc_exe_controller")" --help 2>/dev/null </dev/null |
    sed -n 's/.*--profile TEXT=\([^ ]*\).*/\1/p' | head -n 1)"
  for ((i = 0; i < ${#svc_args_controller[@]}; i++)); do
    [[ ${svc_args_controller[i]} == --profile ]] && controller_profile="${svc_args_controller[i + 1]:-}"
  done
fi
rec_cmd=("$bin/amsys-record" --out "$out" --mode "$mode" --dds "$rec_dds" --domain "$domain"
  --scenario "$scenario" --log-level "$log_level" "${security_args[@]}")
# The DDS interface of each host (loopback when none is named), and with unicast discovery the
# static peers: every host's address in the deployment (docs/architecture.md, "Discovery without
# multicast").
net_args() {  # PREFIX (rec or svc_NAME): prints nothing, fills net
  local itf="${1}_interface" addr="${1}_address"
  net=()
  [[ -z ${!itf} ]] || net+=(--dds-interface "${!addr}")
  [[ $dep_discovery != unicast ]] || net+=(--dds-peers "$dep_peers")
}
net_args rec
rec_cmd+=("${net[@]}")
[[ -z $controller_profile ]] || rec_cmd+=(--profile "$controller_profile")
start record "$rec_core" "${rec_cmd[@]}" "${rec_args[@]}"
for ((t = 0; t < 100; t++)); do
  grep -q "amsys-record: recording" "$out/logs/record.log" 2>/dev/null && break
  check_ended record || break
  sleep 0.1
done
if ! grep -q "amsys-record: recording" "$out/logs/record.log" 2>/dev/null; then
  say "amsys-record did not start; see $out/logs/record.log"
  failed=1
fi

if ((failed == 0)); then
  for n in "${dep_services[@]}"; do
    v="${n//-/_}"
    exe="svc_exe_$v" dds="svc_dds_$v" core="svc_core_$v" args="svc_args_$v[@]"
    path="$(exe_path "${!exe}")"
    cmd=("$path" --dds "${!dds}" --domain "$domain" --mode "$mode" --log-level "$log_level"
      "${security_args[@]}")
    net_args "svc_$v"
    cmd+=("${net[@]}")
    if timeout -k 1 5 "$path" --help 2>/dev/null </dev/null | grep -q -- "--scenario"; then
      cmd+=(--scenario "$scenario")
    fi
    # Lockstep: the plant's start barrier also waits for the recorder (a reader of truth), so
    # that the recording misses no step.
    [[ $mode == lockstep && $(basename "${!exe}") == amsys-plant ]] && cmd+=(--truth-readers 1)
    # The plant's loop latency and period counts, which amsys-report puts into metrics.json
    # under "latency" (docs/architecture.md, "Loop latency").
    [[ $(basename "${!exe}") == amsys-plant ]] && cmd+=(--latency-out "$out/latency.json")
    # The supervisor names a silent host when it knows where each service runs.
    [[ $(basename "${!exe}") == amsys-supervisor ]] && cmd+=(--service-hosts "$dep_service_hosts")
    cmd+=("${!args}")
    start "$n" "${!core}" "${cmd[@]}"
    host="svc_${v}_host"
    say "started $n (pid ${pid[$n]}, ${!dds}${!core:+, core ${!core}}, host ${!host})"
  done
  sleep 0.5
  for n in "${dep_services[@]}"; do check_ended "$n" >/dev/null || true; done
fi

# Healthy: the supervisor has reported every known service of the deployment ok (state 0) at
# least once. (Under load a realtime run may be "degraded" for a while: missed deadlines are
# counted and reported, not a reason to give up the run.) The samples are kept in
# DIR/logs/health.jsonl.
ids=""
for n in "${dep_services[@]}"; do
  id="svc_id_${n//-/_}"
  [[ -n ${!id:-} ]] && ids+="${ids:+,}${!id}"
done
if ((failed == 0 && interrupted == 0 && health_timeout > 0)) && [[ -n ${svc_id_supervisor:-} ]]; then
  # Watched where the supervisor runs (else where the recorder does): across hosts, the services
  # named "unseen" are then those the supervisor never matched.
  w=rec w_dds="$rec_dds"
  [[ $svc_supervisor_kind == ssh ]] || w=svc_supervisor w_dds="$svc_dds_supervisor"
  w_kind="${w}_kind" w_ns="${w}_ns"
  net_args "$w"
  topic=("$bin/amsys-topic" echo health --json --timeout "$health_timeout" --dds "$w_dds"
    --domain "$domain" --log-level warn "${net[@]}" "${security_args[@]}")
  [[ ${!w_kind} != netns ]] || topic=(ip netns exec "${!w_ns}" "${topic[@]}")
  "${topic[@]}" </dev/null >"$out/logs/health.jsonl" 2>/dev/null &
  health_pid=$!
  end=$((SECONDS + health_timeout)) healthy=0 why=""
  while ((SECONDS < end && failed == 0 && interrupted == 0)); do
    if why="$(python3 "$root/deploy/deployment.py" health "$ids" <"$out/logs/health.jsonl" 2>&1)"; then
      healthy=1
      break
    fi
    for n in "${dep_services[@]}"; do check_ended "$n" >/dev/null || true; done
    [[ -n ${status[$dep_ends_with]:-} ]] && break  # the run is already over (fast lockstep)
    sleep 0.3
  done
  kill -TERM "$health_pid" 2>/dev/null
  wait "$health_pid" 2>/dev/null
  if ((healthy)); then
    say "every service reported ok by the supervisor"
  elif [[ ${status[$dep_ends_with]:-} == 0 ]]; then
    say "the run ended before the health check completed"
  elif ((failed == 0 && interrupted == 0)); then
    say "not every service was reported ok within $health_timeout s: ${why:-no health samples}"
    failed=1
  fi
fi

# Until the end of the scenario, a failure, Ctrl-C or --timeout.
wall_end=$((SECONDS + max_wall))
while ((failed == 0 && interrupted == 0)); do
  for n in "${dep_services[@]}"; do check_ended "$n" || true; done
  if [[ -n ${status[$dep_ends_with]:-} ]] && ((keep_going == 0 || status[$dep_ends_with] == 0)); then
    say "$dep_ends_with ended: end of the run"
    break
  fi
  if ! check_ended record && ((keep_going == 0 || ${reported_record:-0} == 0)); then
    say "amsys-record ended early"
    reported_record=1
    ((keep_going)) || { failed=1; break; }
  fi
  if ((SECONDS >= wall_end)); then
    say "the run did not end within $max_wall s (--timeout)"
    failed=1
    break
  fi
  sleep 0.2
done
((interrupted)) && say "interrupted: stopping"
stop_all
for n in "${order[@]}"; do
  if [[ ${status[$n]:-} != 0 ]]; then
    failed=1
    say "$n: exit status ${status[$n]:-unknown}; log: $out/logs/$n.log"
  fi
done
wait 2>/dev/null  # the log prefixers
fetch_remote_logs

if ((report)); then
  if "$bin/amsys-report" "$out" > >(prefixed report) 2>&1; then
    say "report: $out/summary.md"
  else
    say "amsys-report failed; see $out/logs/report.log"
    failed=1
  fi
  wait 2>/dev/null
fi
((interrupted)) && exit 130
if ((failed)); then
  say "run FAILED: $out"
  exit 1
fi
say "run complete: $out"
exit 0
