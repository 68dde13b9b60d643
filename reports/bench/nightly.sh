#!/usr/bin/env bash
# One night of a benchmark: finish the run an earlier night left cut (same build and
# suite), else start a new run; then write the history dashboard.
#
#   reports/bench/nightly.sh MULTIGOAL SUITE HISTORY.db DASHBOARD_DIR [bench options...]
#
# Exit: 0 every task recorded and the dashboard written; 3 the run was cut again (the
# next night resumes it; the dashboard shows what it has); 2 bad arguments or inputs.
# A run cut under another build or suite cannot be resumed by this one (it would mix two
# commits in one run): it stays in the history as interrupted and a new run starts.
# REPORT_OPTIONS (environment) is passed to `report`, e.g. "--fail-on-regression --last 20".
set -uo pipefail
if [ $# -lt 4 ]; then
  echo "usage: $0 MULTIGOAL SUITE HISTORY.db DASHBOARD_DIR [bench options...]" >&2
  exit 2
fi
multigoal=$1 suite=$2 db=$3 dashboard=$4
shift 4

log=$(mktemp)
trap 'rm -f "$log"' EXIT
rc=0
"$multigoal" bench --suite "$suite" --db "$db" --resume "$@" 2>"$log" || rc=$?
cat "$log" >&2
if [ "$rc" -eq 2 ] && grep -q "run without --resume to start a new run" "$log"; then
  echo "nightly: the cut run is of another build or suite: starting a new run" >&2
  rc=0
  "$multigoal" bench --suite "$suite" --db "$db" "$@" || rc=$?
fi
if [ "$rc" -ne 0 ] && [ "$rc" -ne 3 ]; then exit "$rc"; fi

report_rc=0
# shellcheck disable=SC2086  # REPORT_OPTIONS is a list of words
"$multigoal" report --db "$db" --out "$dashboard" ${REPORT_OPTIONS:-} || report_rc=$?
if [ "$rc" -eq 0 ]; then exit "$report_rc"; fi
exit "$rc"
