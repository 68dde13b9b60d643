#!/usr/bin/env bash
# Installs the Debian packages multigoal builds and runs with (what the main job needs);
# --tests adds those only the tests, benchmarks and CI's sanitizer and fuzz runs use (the
# test command passes it). Slurm is among those: `bench slurm` and `bnb slurm` submit to
# the cluster's own Slurm, and only the tests start one of their own.
# Idempotent: apt-get runs only when something is missing. Run as root (or with sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  coinor-libipopt-dev        # the NLP solver: Ipopt 3.11 with MUMPS
  libeigen3-dev              # small dense linear algebra in the transcription
  nlohmann-json3-dev         # instance and result files
  libcli11-dev               # the command line
  gnuplot-nox                # report figures
  libopenblas0-serial        # BLAS under MUMPS: faster than the reference BLAS, one thread
  coinor-libbonmin-dev       # the outside reference: Bonmin's MINLP branch-and-bound
  libnlopt-cxx-dev           # the energy surrogate's passage-time optimisation
  libsqlite3-dev             # the benchmark history
)
if [ "${1:-}" = "--tests" ]; then
  packages+=(
    libgtest-dev             # the test suite
    libbenchmark-dev         # micro-benchmarks of the hot paths
    slurm-wlm munge          # bench slurm's test: a private single-node Slurm (tests/slurm/private_slurm.sh)
    clang libclang-rt-dev    # .ci/sanitize.sh and .ci/fuzz.sh: ASan, UBSan and libFuzzer (the runtimes are only recommended)
    chromium                 # test_browser: the reports opened in a real (headless) browser
  )
fi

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
