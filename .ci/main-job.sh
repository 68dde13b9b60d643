#!/usr/bin/env bash
# The main job: installs, builds, and runs the paper's seven instances — the
# multi-start heuristic against the paper's two orders solved by the fixed-order
# optimiser — then verifies every result and tabulates them in out/paper/.
# Usage: bash .ci/main-job.sh [OUT_DIR]   (JOBS=n to set worker processes)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/paper}
jobs=${JOBS:-$(nproc)}

bash .ci/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target multigoal
mkdir -p "$out"

mg=./build/multigoal
files=()
start=$(date +%s)
for name in LIN-12A LIN-12B LIN-18A LIN-18B LIN-18C LAT-12 LAT-18; do
  inst=instances/$name.json
  echo "== $name: multi-start heuristic (--jobs $jobs)" >&2
  status=0
  "$mg" heuristic "$inst" --jobs "$jobs" --out "$out/$name-multistart.json" >&2 || status=$?
  [ "$status" -le 0 ] || [ "$status" -eq 3 ] || exit "$status"
  files+=("$out/$name-multistart.json")
  for ref in paper-multistart paper-bonmin; do
    echo "== $name: the paper's $ref order" >&2
    status=0
    "$mg" solve "$inst" --order "reference:$ref" --quiet --out "$out/$name-$ref.json" || status=$?
    [ "$status" -le 0 ] || [ "$status" -eq 3 ] || exit "$status"
    files+=("$out/$name-$ref.json")
  done
done
"$mg" summary "${files[@]}" --csv "$out/summary.csv" > "$out/summary.md"
echo >&2
cat "$out/summary.md"
echo >&2
echo "main job: $(( $(date +%s) - start )) s; table in $out/summary.md and $out/summary.csv" >&2
