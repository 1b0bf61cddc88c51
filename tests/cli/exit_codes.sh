#!/usr/bin/env bash
# The CLI's exit codes and messages: 0 ok, 2 bad input (file:line:key), 3 numerical failure.
# Usage: exit_codes.sh DEMVOF SOURCE_DIR
set -u
demvof=$1; src=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fail=0
expect() {  # expect CODE PATTERN -- command...
  local code=$1 pattern=$2; shift 3
  "$@" >"$work/out" 2>&1; local rc=$?
  if [[ $rc -ne $code ]] || ! grep -qF -- "$pattern" "$work/out"; then
    echo "FAIL: '$*' exit $rc (want $code), output:"; sed 's/^/  | /' "$work/out"; fail=1
  else
    echo "ok: exit $rc: $(grep -F -- "$pattern" "$work/out" | head -1)"
  fi
}
sed 's/radius = 0.15/radius = "15 kg"/' "$src/cases/validation/deformation-sphere.toml" > "$work/bad-unit.toml"
sed 's/^cells = .*/cells = [48, 48]/' "$src/cases/validation/deformation-sphere.toml" > "$work/bad-type.toml"
expect 0 "is valid" -- "$demvof" validate "$src/cases/validation/deformation-sphere.toml"
expect 2 "bad-unit.toml:21: key 'interface.radius': wrong unit 'kg'" -- "$demvof" validate "$work/bad-unit.toml"
expect 2 "bad-type.toml:9: key 'domain.cells': expects an array of 3 integers" -- "$demvof" run "$work/bad-type.toml" --out "$work/o1"
expect 2 "command line --set: key 'vof.cfl': value 2 is out of range" -- "$demvof" run "$src/cases/validation/deformation-sphere.toml" --set vof.cfl=2 --out "$work/o2"
expect 2 "unknown key (did you mean 'time.end'?)" -- "$demvof" validate "$src/cases/validation/deformation-sphere.toml" --set time.edn=1
expect 3 "time.dt_fixed = 0.1 s is above the stable bound" -- "$demvof" run "$src/cases/validation/deformation-sphere.toml" --set time.dt_fixed=0.1 --out "$work/o3"
expect 2 "key 'geometry.vessel': the case has no vessel" -- "$demvof" geometry "$src/cases/validation/deformation-sphere.toml" --out "$work/g1"
expect 0 "\"open_volume_below_level\"" -- "$demvof" geometry "$src/cases/stirred-tank/flat-baffled.toml" --out "$work/g2"
[[ -f "$work/g2/impeller.stl" && -f "$work/g2/voxels.xdmf" ]] || { echo "FAIL: demvof geometry wrote no STL or voxel preview"; fail=1; }
expect 0 "hdf5" -- "$demvof" info
expect 0 "| \`end\` | number | s | **required**" -- "$demvof" schema --markdown
[[ -f "$work/o3/checkpoint-failed.h5" ]] || { echo "FAIL: no checkpoint-failed.h5 after the refused dt"; fail=1; }
[[ -f "$work/o3/summary.json" ]] && grep -q '"status": "numerical_failure"' "$work/o3/summary.json" ||
  { echo "FAIL: summary.json does not record the failure"; fail=1; }
exit $fail
