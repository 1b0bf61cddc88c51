#!/usr/bin/env bash
# The README's main job in short form: the demo case (the coupled stirred tank) writes
# fields, particles, XDMF, time series, summary and the Catalyst images (with DISPLAY
# unset: its own Xvfb); ParaView opens the result; no particle is lost or leaves the
# vessel, and the liquid volume is kept.
# Usage: demo_short.sh DEMVOF SOURCE_DIR
set -eu
demvof=$1; src=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
env -u DISPLAY "$demvof" run "$src/cases/demo.toml" --out "$work/demo" --set time.end=0.2 --images 2>&1 | tail -4
for p in free_surface mid_slice top_view chart; do
  n=$(ls "$work/demo/images/${p}_"*.png 2>/dev/null | wc -l)
  [[ $n -eq 3 ]] || { echo "FAIL: $n images of $p, expected 3 (t = 0, 0.1, 0.2 s)"; exit 1; }
done
for f in summary.json timeseries.csv fields.xdmf particles.xdmf checkpoint.h5 fields/fields_000002.h5; do
  [[ -f "$work/demo/$f" ]] || { echo "FAIL: $f missing"; exit 1; }
done
grep -q '"status": "completed"' "$work/demo/summary.json"
python3 - "$work/demo" <<'PY'
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/timeseries.csv")))
s = json.load(open(d + "/summary.json"))
names = [m["name"] for m in s["active_models"]]
for m in ("coupling", "dem", "fluid", "geometry", "impeller"):
    assert m in names, names
    assert m in s["wall_time"]["modules"], s["wall_time"]
assert "catalyst" in s["wall_time"]["modules"], s["wall_time"]
count = {float(r["particle_count"]) for r in rows}
overlap = max(float(r["max_overlap"]) for r in rows)
drift = max(abs(float(r["liquid_volume_drift"])) for r in rows)
assert count == {3000.0}, count
assert overlap < 0.25, overlap  # Hertzian: below the impact overlap at the blade tip speed
assert drift < 1e-6, drift
print("ok: %d rows, 3000 particles throughout, max overlap %.3f d, |volume drift| %.1e" % (len(rows), overlap, drift))
PY
pvpython - "$work/demo/fields.xdmf" "$work/demo/particles.xdmf" <<'PY'
import sys, math
from paraview.simple import XDMFReader
from paraview import servermanager
r = XDMFReader(FileNames=[sys.argv[1]]); r.UpdatePipelineInformation()
assert [round(t, 6) for t in r.TimestepValues] == [0.0, 0.1, 0.2], r.TimestepValues
r.UpdatePipeline(0.2); img = servermanager.Fetch(r)
a = img.GetCellData().GetArray("alpha")
assert img.GetNumberOfCells() == 32 * 32 * 42 and a is not None and a.GetRange()[1] > 0.99
p = XDMFReader(FileNames=[sys.argv[2]]); p.UpdatePipelineInformation(); p.UpdatePipeline(0.2)
pts = servermanager.Fetch(p)
n = pts.GetNumberOfPoints()
rmax = max(math.hypot(*pts.GetPoint(i)[:2]) for i in range(n))
assert n == 3000 and rmax < 0.095 - 0.001 + 0.0002, (n, rmax)  # every sphere inside the vessel wall, overlapping it by < 0.1 d
print("ok: ParaView opened the demo's fields and particles: 3 times, alpha range", a.GetRange(), "3000 particles, r_max", round(rmax, 4))
PY
