#!/usr/bin/env bash
# Runs each libFuzzer harness of tests/fuzz (README.md there): first on its saved
# regressions, then FUZZ_SECONDS (default 30) of fuzzing from a copy of its seed corpus, so
# new corpus entries never land in the git tree. Any crash, exception other than InputError,
# sanitizer report, leak, out-of-memory or hang fails; the input is kept in
# build-sanitize/fuzz-artifacts/NAME/ (README.md: reproducing a finding).
# Usage: bash .ci/fuzz.sh   (after .ci/install-deps.sh; shares its tree with sanitize.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
build=build-sanitize
jobs=$(nproc)
seconds=${FUZZ_SECONDS:-30}
names=(instance result suite worker_message)

# The same configuration as sanitize.sh, so that one tree serves both.
generator=()
[ -f "$build/CMakeCache.txt" ] || generator=(-G Ninja)
cmake -S . -B "$build" "${generator[@]}" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" -DMULTIGOAL_SANITIZE=ON -DMULTIGOAL_FUZZ=ON \
  -DMULTIGOAL_BUILD_BENCHMARKS=OFF -DCMAKE_UNITY_BUILD=OFF >/dev/null
cmake --build "$build" -j"$jobs" --target multigoal_fuzzers

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
artifacts=$PWD/$build/fuzz-artifacts
rm -rf "$artifacts"
export ASAN_OPTIONS=detect_leaks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

fuzz_one() {
  local name=$1 bin=$PWD/$build/tests/fuzz/fuzz_$1 log=$work/$1.log
  mkdir -p "$work/$name" "$artifacts/$name"
  cp tests/fuzz/corpus/"$name"/* "$work/$name/"
  shopt -s nullglob
  local regressions=(tests/fuzz/regressions/"$name"/*)
  shopt -u nullglob
  if [ "${#regressions[@]}" -gt 0 ] && ! "$bin" "${regressions[@]}" >"$log" 2>&1; then
    echo "fuzz_$name: a saved regression fails again" >>"$log"
    return 1
  fi
  # -timeout: a whole suite of generated instances takes seconds under ASan; a hang, more.
  "$bin" -max_total_time="$seconds" -timeout=60 -dict=tests/fuzz/json.dict -print_final_stats=1 \
    -artifact_prefix="$artifacts/$name/" "$work/$name" >>"$log" 2>&1
}

status=0
pids=()
for name in "${names[@]}"; do
  fuzz_one "$name" &
  pids+=($!)
  if [ "${#pids[@]}" -ge "$jobs" ]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for pid in "${pids[@]}"; do wait "$pid" || status=1; done

for name in "${names[@]}"; do
  log=$work/$name.log
  if grep -qE "^Done [0-9]+ runs" "$log" && ! grep -q "a saved regression fails" "$log"; then
    echo "fuzz_$name: $(grep -E '^Done [0-9]+ runs' "$log" | tail -1)"
  else
    echo "fuzz_$name: FAILED" >&2
    grep -vE '^#[0-9]+[[:space:]]+(NEW|REDUCE|pulse|INITED)' "$log" >&2
    status=1
  fi
done
exit "$status"
