#!/usr/bin/env bash
# Installs every build and test dependency of kickoff from Debian 12's packages.
# Idempotent: when everything is present it only runs dpkg-query and exits.
# Usage: scripts/install-deps.sh [--real-stack]
#   --real-stack  also what building rcssserver 19 from source needs beyond the
#                 above (bison, flex, and libfl-dev for FlexLexer.h, which
#                 flex only recommends): .ci/run passes it before
#                 ../shared/rcss/build.sh.
set -euo pipefail

packages=(
  g++ cmake ninja-build pkg-config
  libboost1.81-all-dev libboost-url1.81-dev  # all-dev leaves Boost.URL out
  libsqlite3-dev sqlite3
  nlohmann-json3-dev
  libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libcli11-dev
  libeigen3-dev
  zlib1g-dev
  libssl-dev
  clang-14 libclang-rt-14-dev
  clang-format universal-ctags
  slurm-wlm munge iproute2
  jq
  chromium libjs-chart.js fonts-dejavu-core
)
if [[ ${1:-} == --real-stack ]]; then
  packages+=(bison flex libfl-dev)
elif [[ $# -gt 0 ]]; then
  echo "usage: $0 [--real-stack]" >&2
  exit 2
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
# The Slurm and munge packages would start their system services; the tests
# start their own on loopback. A policy-rc.d of our own (when there is none)
# keeps the package scripts from starting anything during the install.
policy=/usr/sbin/policy-rc.d
if [[ ! -e $policy ]]; then
  printf '#!/bin/sh\nexit 101\n' | "${sudo_cmd[@]}" tee "$policy" >/dev/null
  "${sudo_cmd[@]}" chmod 755 "$policy"
  trap '"${sudo_cmd[@]}" rm -f "$policy"' EXIT
fi
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
