#!/usr/bin/env bash
# The include rule of docs/architecture.md: every project include names its folder
# ("model/instance.hpp", "minlp/branch_and_bound.hpp"), the file exists, and no include
# runs upward: a folder includes only itself and the folders it is allowed below.
# Prints each violation and exits 1 if there is any.
set -euo pipefail
root="${1:-$(cd "$(dirname "$0")/.." && pwd)}"
cd "$root"

core="base model nlp collocation solve run"
declare -A allowed=(
  [base]=""
  [model]="base"
  [nlp]="base"
  [collocation]="base model nlp"
  [solve]="base model nlp collocation"
  [run]="base"
  [heuristic]="$core"
  [baselines]="$core heuristic"
  [minlp]="$core heuristic"
  [reports/bench]="$core"
  [reports]="$core reports/bench"
  [cli]="$core heuristic baselines minlp reports reports/bench"
)
# Where a folder's headers are found: the core and the command line below src/, the methods
# at the top.
location() { case "$1" in heuristic|baselines|minlp|reports|reports/bench) echo "$1" ;; *) echo "src/$1" ;; esac; }

violations=0
files=0
for folder in "${!allowed[@]}"; do
  dir=$(location "$folder")
  for file in "$dir"/*.cpp "$dir"/*.hpp; do
    [ -e "$file" ] || continue
    files=$((files + 1))
    while IFS= read -r line; do
      number=${line%%:*}
      target=$(sed -E 's/^[0-9]+:#include "([^"]+)".*/\1/' <<<"$line")
      if [[ "$target" != */* ]]; then
        echo "$file:$number: \"$target\" does not name its folder"; violations=$((violations + 1)); continue
      fi
      target_folder=${target%/*}
      if [ -z "${allowed[$target_folder]+set}" ]; then
        echo "$file:$number: \"$target\" is in no known folder"; violations=$((violations + 1)); continue
      fi
      if [ ! -f "$(location "$target_folder")/${target##*/}" ]; then
        echo "$file:$number: \"$target\" does not exist"; violations=$((violations + 1)); continue
      fi
      if [ "$target_folder" != "$folder" ] && [[ " ${allowed[$folder]} " != *" $target_folder "* ]]; then
        echo "$file:$number: $folder includes $target_folder, which is above it"; violations=$((violations + 1))
      fi
    done < <(grep -nE '^#include "' "$file" || true)
  done
done
# A source file outside every known folder would escape the rule.
while IFS= read -r file; do
  folder=${file%/*}; folder=${folder#src/}
  if [ -z "${allowed[$folder]+set}" ]; then echo "$file: in no known folder"; violations=$((violations + 1)); fi
done < <(find src heuristic minlp baselines reports -name '*.[ch]pp' | sort)
echo "checked $files files: $violations violations"
[ "$violations" -eq 0 ]
