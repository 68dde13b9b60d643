#!/usr/bin/env bash
# A bench history to look at: RUNS runs of the smoke suite, then one run of it with two
# deliberate changes, then the history dashboard. The changes keep every task's name, as
# a code change would: "nearest" orders by random draws instead (worse energies) and the
# heuristic solves five times as many candidates (slower). The dashboard's plots mark
# the last run's flags on those tasks.
#
#   reports/bench/demo-history.sh BUILD/multigoal OUT_DIR [RUNS]   (default 10 runs)
#
# OUT_DIR/history.db, OUT_DIR/dashboard/index.html. About 1.5 minutes per run on 2 cores.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 MULTIGOAL OUT_DIR [RUNS]" >&2
  exit 2
fi
multigoal=$(realpath "$1")
out=$2
runs=${3:-10}
here=$(cd "$(dirname "$0")" && pwd)
suites=$(cd "$here/../../instances/suites" && pwd)
mkdir -p "$out"
db=$out/history.db

for ((k = 1; k <= runs; ++k)); do
  echo "demo-history: run $k of $runs"
  "$multigoal" bench --suite "$suites/smoke.json" --db "$db" --jobs 2 > "$out/bench-$k.log" 2>&1
done

# The changed suite: the same name and tasks, two commands changed; instance paths made
# absolute, as the copy lives elsewhere.
changed=$out/smoke-changed.json
sed -e "s|\"\\.\\./|\"$suites/../|g" \
    -e 's|"baseline", "--method", "nearest"|"baseline", "--method", "random", "--count", "1"|' \
    -e 's|"--nlp-top", "6"|"--nlp-top", "30"|' \
    "$suites/smoke.json" > "$changed"
grep -q '"random"' "$changed" && grep -q '"30"' "$changed" || { echo "demo-history: the suite changes did not apply" >&2; exit 1; }
echo "demo-history: run $((runs + 1)), the changed suite"
"$multigoal" bench --suite "$changed" --db "$db" --jobs 2 > "$out/bench-$((runs + 1)).log" 2>&1

"$multigoal" report --db "$db" --out "$out/dashboard"
