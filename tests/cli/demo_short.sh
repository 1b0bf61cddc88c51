#!/usr/bin/env bash
# The README's main job in short form: the demo case writes fields, XDMF, time series,
# summary and the Catalyst images (with DISPLAY unset: its own Xvfb), ParaView opens the
# result, and the volume is conserved.
# Usage: demo_short.sh DEMVOF SOURCE_DIR
set -eu
demvof=$1; src=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
env -u DISPLAY "$demvof" run "$src/cases/demo.toml" --out "$work/demo" --set time.end=0.5 --set output.interval=0.25 --images 2>&1 | tail -4
for p in free_surface mid_slice top_view chart; do
  n=$(ls "$work/demo/images/${p}_"*.png 2>/dev/null | wc -l)
  [[ $n -eq 6 ]] || { echo "FAIL: $n images of $p, expected 6 (t = 0, 0.1, ..., 0.5 s)"; exit 1; }
done
for f in summary.json timeseries.csv fields.xdmf checkpoint.h5 fields/fields_000002.h5; do
  [[ -f "$work/demo/$f" ]] || { echo "FAIL: $f missing"; exit 1; }
done
grep -q '"status": "completed"' "$work/demo/summary.json"
python3 - "$work/demo" <<'PY'
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/timeseries.csv")))
drift = max(abs(float(r["liquid_volume_drift"])) for r in rows)
amin = min(float(r["alpha_min"]) for r in rows); amax = max(float(r["alpha_max"]) for r in rows)
s = json.load(open(d + "/summary.json"))
assert [m["name"] for m in s["active_models"]] == ["flow", "vof"], s["active_models"]
assert "vof" in s["wall_time"]["modules"] and "catalyst" in s["wall_time"]["modules"], s["wall_time"]
assert drift < 1e-12 and amin > -1e-12 and amax < 1 + 1e-12, (drift, amin, amax)
print("ok: %d rows, |volume drift| %.2e, alpha in [%.1e, 1%+.1e]" % (len(rows), drift, amin, amax - 1))
PY
pvpython - "$work/demo/fields.xdmf" <<'PY'
import sys
from paraview.simple import XDMFReader
from paraview import servermanager
r = XDMFReader(FileNames=[sys.argv[1]]); r.UpdatePipelineInformation()
assert list(r.TimestepValues) == [0.0, 0.25, 0.5], r.TimestepValues
r.UpdatePipeline(0.5); img = servermanager.Fetch(r)
a = img.GetCellData().GetArray("alpha")
assert img.GetNumberOfCells() == 48 ** 3 and a is not None and a.GetRange()[1] > 0.99
print("ok: ParaView opened the demo's fields.xdmf: 3 times, alpha range", a.GetRange())
PY
