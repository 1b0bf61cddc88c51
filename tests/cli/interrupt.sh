#!/usr/bin/env bash
# Ctrl-C on a running case: exit 130, a checkpoint, a message naming it; the restart
# finishes the run and gives the same final fields as an uninterrupted run.
# Usage: interrupt.sh DEMVOF SOURCE_DIR
set -u
demvof=$1; src=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
args=(--set time.end=1.0 --set output.interval=0.5 --set domain.cells=[40,40,40] --threads 1)  # a transport case
"$demvof" run "$src/cases/validation/deformation-sphere.toml" --out "$work/full" "${args[@]}" >/dev/null 2>&1 || { echo "FAIL: full run"; exit 1; }
"$demvof" run "$src/cases/validation/deformation-sphere.toml" --out "$work/cut" "${args[@]}" >"$work/log" 2>&1 &
pid=$!
# wait until it is stepping, then Ctrl-C
for _ in $(seq 100); do [[ -f "$work/cut/timeseries.csv" ]] && (( $(wc -l < "$work/cut/timeseries.csv") > 5 )) && break; sleep 0.05; done
kill -INT $pid; wait $pid; rc=$?
cat "$work/log" | tail -3
[[ $rc -eq 130 ]] || { echo "FAIL: exit $rc after SIGINT, want 130"; exit 1; }
grep -q "checkpoint written to $work/cut/checkpoint.h5" "$work/log" || { echo "FAIL: message does not name the checkpoint"; exit 1; }
grep -q "continue with: demvof run" "$work/log" || { echo "FAIL: no restart hint"; exit 1; }
"$demvof" run "$src/cases/validation/deformation-sphere.toml" --out "$work/cut" "${args[@]}" --restart "$work/cut/checkpoint.h5" >/dev/null 2>&1 ||
  { echo "FAIL: restart"; exit 1; }
cmp "$work/full/fields/fields_000002.h5" "$work/cut/fields/fields_000002.h5" || { echo "FAIL: final fields differ"; exit 1; }
echo "ok: interrupted with 130, restarted, final field file identical to the uninterrupted run"
