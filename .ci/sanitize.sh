#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer run of a quick subset of the tests: the
# instance and result readers, the worker pool and task runner, the transcription, and one
# search of each kind. The clang tree build-sanitize also holds the fuzz harnesses
# (.ci/fuzz.sh configures it the same way), so CI builds one extra tree only.
# Usage: bash .ci/sanitize.sh   (after .ci/install-deps.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
build=build-sanitize
jobs=$(nproc)

# Debug at -O1: faster to build than -O2, and assertions (the project's and Eigen's) stay on.
generator=()
[ -f "$build/CMakeCache.txt" ] || generator=(-G Ninja)
cmake -S . -B "$build" "${generator[@]}" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" -DMULTIGOAL_SANITIZE=ON -DMULTIGOAL_FUZZ=ON \
  -DMULTIGOAL_BUILD_BENCHMARKS=OFF -DCMAKE_UNITY_BUILD=OFF >/dev/null
# Not the multigoal binary nor the tests that run it: with the command line's libraries the
# tree takes about twice as long to build.
cmake --build "$build" -j"$jobs" --target test_instance test_worker_pool test_collocation test_multistart \
  test_local_search test_branch_and_bound test_baselines

tests='^(InstanceFromJson|InstanceToJson|LoadInstance|ShippedInstances|StartConfiguration|CheckVisitOrder)\.'
tests+='|^(WorkerPool|WorkerPoolDeathTest|TaskRunner|GaussLobatto|Transcription|TranscriptionDerivatives)\.'
tests+='|^Multistart\.(ResultJsonFollowsTheContract|BadOptionsAreRejectedNamingTheOption|TinyTimeLimitEndsTheRunHonestly)$'
tests+='|^LocalSearch\.(OptionsAreValidated|FromAPoorStartItImprovesAndRecordsRealImprovements)$'
tests+='|^BranchAndBound\.(OptionsValidated|NodeLimit|InterruptStopsCleanly|FourWaypointsExhaustedBestBound)$'
tests+='|^OrderBaselines\.|^Baselines\.SingleOrderMethodsSolveTheirOrder$'
# Raises SIGSEGV on purpose and wants the worker killed by it: run apart, without ASan's
# SEGV handler, which would report the signal and exit instead.
segv='^WorkerPool\.SegfaultInHandlerFailsOnlyItsTask$'

# Reports go to files: a sanitizer stops the process it finds something in, but that may be
# a worker process, whose death a test can take for an expected failure.
logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT
# Leak checking needs no suppressions: Ipopt, MUMPS and the other system libraries leak
# nothing that these tests reach.
export ASAN_OPTIONS="detect_leaks=1:log_path=$logs/asan"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$logs/ubsan"
status=0
ctest --test-dir "$build" --output-on-failure --no-tests=error -j"$jobs" -R "$tests" -E "$segv" || status=$?
ASAN_OPTIONS="$ASAN_OPTIONS:handle_segv=0" ctest --test-dir "$build" --output-on-failure --no-tests=error -R "$segv" ||
  status=$?
if compgen -G "$logs/*" >/dev/null; then
  echo "sanitize.sh: sanitizer reports:" >&2
  for f in "$logs"/*; do echo "== $f" >&2; cat "$f" >&2; done
  status=1
fi
exit "$status"
