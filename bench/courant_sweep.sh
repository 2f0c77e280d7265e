#!/usr/bin/env bash
# Time-step safety (issue 5): the elastic excavation of examples/kirsch.json at a coarse spacing
# for each Courant number C (solver.courant), up to the blow-up. Not part of the tests.
#   bench/courant_sweep.sh BUILD_DIR OUT.csv [C ...] [-- extra --set options]
# Defaults: dx = 1 m, run stage 2000 steps. One CSV row per C: exit code of ikspes-solve, steps
# done, the largest speed after the excavation (history.csv), the blow-up message (or "") and
# the last frame written, and for a finished run the Kirsch L2(sigma_tt, [a, 3a]) of
# ikspes-kirsch.
set -euo pipefail
build=${1:?build dir}; out=${2:?output csv}; shift 2
cs=(); extra=()
while [ $# -gt 0 ]; do
  if [ "$1" = "--" ]; then shift; extra=("$@"); break; fi
  cs+=("$1"); shift
done
[ ${#cs[@]} -gt 0 ] || cs=(0.1 0.25 0.5 0.75 1.0 1.25 1.5 2.0)
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "courant,exit,steps,wall_s,max_speed_run,l2_stt_1_3,last_frame,message,options" > "$out"
for c in "${cs[@]}"; do
  run="$work/run-$c"
  sets=(--set discretisation.spacing=1 --set stages.2.steps=2000 --set output.every=500
        --set "solver.courant=$c" "${extra[@]}")
  "$build/tools/ikspes-seed" "$root/examples/kirsch.json" -o "$run" "${sets[@]}" > "$work/log" 2>&1 ||
    { cat "$work/log"; exit 1; }
  set +e
  /usr/bin/time -f "%e" -o "$work/time" "$build/tools/ikspes-solve" -o "$run" > "$work/log" 2> "$work/err"
  rc=$?
  set -e
  msg=$(grep -m1 "blow-up" "$work/err" || true)
  l2=""
  if [ $rc -eq 0 ]; then
    "$build/tools/ikspes-kirsch" "$run" --no-plots > /dev/null || true
    l2=$(python3 -c "import json;print(round(json.load(open('$run/kirsch.json'))['l2_stt_1_3'],5))")
  fi
  steps=$(tail -1 "$run/history.csv" | cut -d, -f1)
  vmax=$(python3 -c "import csv;print(max(float(r['max_speed']) for r in csv.DictReader(open('$run/history.csv')) if r['stage'] in ('run', 'initial')))")
  last=$(tail -1 "$run/frames.csv" | cut -d, -f1,2,4)
  printf '%s,%s,%s,%s,%s,%s,"%s","%s","%s"\n' "$c" "$rc" "$steps" "$(cat "$work/time" | tail -1)" \
    "$vmax" "$l2" "$last" "${msg//\"/\'}" "${extra[*]:-default}" >> "$out"
  tail -1 "$out"
done
