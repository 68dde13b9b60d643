#!/usr/bin/env bash
# Installs every Debian package multigoal builds, tests or reports with.
# Idempotent: apt-get skips what is already there. Run as root (or through sudo).
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  coinor-libipopt-dev        # the NLP solver (with MUMPS)
  coinor-libbonmin-dev       # the outside MINLP reference
  libnlopt-cxx-dev           # the energy surrogate's optimiser
  libsuitesparse-dev         # sparse linear algebra
  libeigen3-dev              # small dense linear algebra
  libgtest-dev libgmock-dev  # tests
  libbenchmark-dev           # micro-benchmarks
  libcli11-dev nlohmann-json3-dev libsqlite3-dev
  gnuplot-nox                # report figures
)

if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then exec sudo -E bash "$0" "$@"; fi
  echo "install-deps.sh: must run as root (apt-get install)" >&2
  exit 1
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "install-deps.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
