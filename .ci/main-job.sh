#!/usr/bin/env bash
# The main job: installs, builds, and runs `multigoal paper` — the multi-start
# heuristic (paper-faithful and improved), the ordering baselines, the paper's own
# orders, the in-house branch-and-bound and Bonmin on the paper's seven instances, every
# result verified — into a report in out/paper/ (index.html, index.md, results.csv).
# Usage: bash .ci/main-job.sh [OUT_DIR]; JOBS=n for workers.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/paper}
jobs=${JOBS:-0}

bash .ci/install-deps.sh
# Ninja for a new tree: it compiles a target's files while the libraries below it still
# link, which keeps both cores busy (an existing tree keeps its generator).
generator=()
[ -f build/CMakeCache.txt ] || generator=(-G Ninja)
# Neither the tests nor the micro-benchmarks: their packages are not installed here.
cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DMULTIGOAL_BUILD_TESTS=OFF \
  -DMULTIGOAL_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build -j"$(nproc)" --target multigoal
./build/multigoal paper --instances instances --out "$out" --jobs "$jobs"
