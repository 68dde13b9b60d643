#!/usr/bin/env bash
# Installs the dependencies, builds (Release) and runs the whole test suite.
# The README's test command; .ci/run calls it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/install-deps.sh --tests
# Ninja for a new tree (see main-job.sh); the tests and benchmarks on, also in a tree the
# main job configured without them.
generator=()
[ -f build/CMakeCache.txt ] || generator=(-G Ninja)
cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DMULTIGOAL_BUILD_TESTS=ON \
  -DMULTIGOAL_BUILD_BENCHMARKS=ON
cmake --build build -j"$(nproc)"
# The Slurm test (tests/test_slurm.cpp) starts its own private Slurm, and the browser test
# (tests/test_browser.cpp) opens the reports in Chromium; here neither may skip.
MULTIGOAL_REQUIRE_SLURM=1 MULTIGOAL_REQUIRE_CHROMIUM=1 ctest --test-dir build --output-on-failure -j"$(nproc)"
# The smoke benchmark suite (under 2 minutes on 2 cores) and its history report: every method
# runs end to end through the command line. Failed tasks are rows, not a red build;
# regressions are not enforced here (two runs on a loaded machine differ in time).
rm -f build/smoke.db build/smoke.db-wal build/smoke.db-shm
./build/multigoal bench --suite smoke --db build/smoke.db --jobs "$(nproc)"
./build/multigoal report --db build/smoke.db --out build/smoke-report --no-plots
