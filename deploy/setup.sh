#!/usr/bin/env bash
# Idempotent set-up: installs the Debian packages amsys needs (only those missing), then
# configures and builds into build/ (binaries in build/bin/).
#   deploy/setup.sh               install + build build/
#   deploy/setup.sh --sanitize    install + build build-asan/ with ASan + UBSan (AMSYS_SANITIZE=ON)
#   deploy/setup.sh --no-build    install only
#   deploy/setup.sh --target T    build only target T (and what it needs)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${AMSYS_BUILD_DIR:-$root/build}"
sanitize=OFF
do_build=1
target=()
while [ $# -gt 0 ]; do
  arg="$1"
  case "$arg" in
    --target) target=(--target "$2"); shift ;;
    --sanitize) sanitize=ON; build_dir="${AMSYS_ASAN_BUILD_DIR:-$root/build-asan}" ;;
    --no-build) do_build=0 ;;
    -h|--help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup.sh: error: unknown argument '$arg' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

packages=(
  cmake ninja-build g++ pkg-config git
  libeigen3-dev libspdlog-dev libcli11-dev libyaml-cpp-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libfastrtps-dev fastddsgen cyclonedds-dev cyclonedds-tools libssl-dev
  python3 python3-matplotlib python3-yaml iproute2 procps  # python3-yaml: tools/bench/soak.py, tune_robust.py
  stress-ng  # tools/bench/latency-vs-ddsperf.sh --load: a CPU hog per core, bounded
  nftables openssh-client openssh-server
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup.sh: installing ${missing[*]}"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  # openssh-server is for the deploy tests, which start their own sshd inside a bench namespace;
  # the system's ssh service must never run because of amsys (no port 22 opened by installing
  # it): /etc/ssh/sshd_not_to_be_run keeps Debian's ssh unit and init script from starting it,
  # now and at every boot, and a policy-rc.d answering 101 keeps the package's postinst from
  # starting it while installing (where there is no policy-rc.d already).
  policy=""
  if [[ " ${missing[*]} " == *" openssh-server "* ]]; then
    "${sudo_cmd[@]}" mkdir -p /etc/ssh
    "${sudo_cmd[@]}" touch /etc/ssh/sshd_not_to_be_run
    if [ ! -e /usr/sbin/policy-rc.d ]; then
      policy=/usr/sbin/policy-rc.d
      printf '#!/bin/sh\nexit 101\n' | "${sudo_cmd[@]}" tee "$policy" >/dev/null
      "${sudo_cmd[@]}" chmod 755 "$policy"
    fi
  fi
  "${sudo_cmd[@]}" apt-get update -qq
  status=0
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" || status=$?
  [ -z "$policy" ] || "${sudo_cmd[@]}" rm -f "$policy"
  [ "$status" -eq 0 ] || exit "$status"
fi

[ "$do_build" -eq 1 ] || exit 0

if [ ! -f "$build_dir/build.ninja" ]; then
  cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DAMSYS_SANITIZE="$sanitize"
fi
cmake --build "$build_dir" --parallel "${AMSYS_JOBS:-$(nproc)}" "${target[@]}"
