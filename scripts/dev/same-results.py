#!/usr/bin/env python3
"""same-results.py OLD NEW [--cases NAME ...] [--keep DIR]

Runs short cases with two demvof builds and compares what they leave, bit for bit: every
dataset of the final checkpoint and every column of timeseries.csv that is not a wall
time. For a change that must not change results (a refactor, a registry, a kernel seam):
the same inputs must give the same bits. Run with /usr/bin/python3 (h5py, numpy).

The cases (each a few seconds to a minute on 2 cores):
  lattice-drop   cases/validation/dem-lattice-drop.toml   DEM alone
  water-entry    cases/validation/water-entry.toml        coupled: drag, dual grid, VOF, to 0.2 s
  sedimentation  cases/validation/sedimentation-re11.toml one sphere, Schiller-Naumann
  demo           cases/demo.toml to 0.2 s                 the demo tank starting up
  rotating-rsm   cases/validation/rotating-tank.toml      the RSM in a turning vessel, 0.3 s
  rotating-keps  the same with k-epsilon
  rotating-wale  the same with WALE
  stirred-tank   cases/stirred-tank/flat-baffled.toml     the paper's tank, 50,000 spheres, 0.03 s
"""
import argparse
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CASES = {
    "lattice-drop": ("cases/validation/dem-lattice-drop.toml", []),
    "water-entry": ("cases/validation/water-entry.toml", ["time.end=0.2", "output.interval=0.1"]),
    "sedimentation": ("cases/validation/sedimentation-re11.toml", []),
    "demo": ("cases/demo.toml", ["time.end=0.2", "output.interval=0.1", "output.checkpoint_interval=0.2"]),
    "rotating-rsm": ("cases/validation/rotating-tank.toml",
                     ['turbulence.model="rsm"', "time.end=0.3", "output.interval=0.3", "output.checkpoint_interval=0.3"]),
    "rotating-keps": ("cases/validation/rotating-tank.toml",
                      ['turbulence.model="k_epsilon"', "time.end=0.3", "output.interval=0.3",
                       "output.checkpoint_interval=0.3"]),
    "rotating-wale": ("cases/validation/rotating-tank.toml",
                      ['turbulence.model="wale"', "time.end=0.3", "output.interval=0.3", "output.checkpoint_interval=0.3"]),
    "stirred-tank": ("cases/stirred-tank/flat-baffled.toml",
                     ["time.end=0.03", "output.interval=0.03", "output.checkpoint_interval=0.03", "catalyst.interval=0.03"]),
}


def run(binary, case, sets, out):
    cmd = [binary, "run", os.path.join(ROOT, case), "--out", out, "--threads", "2"]
    for s in sets:
        cmd += ["--set", s]
    done = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if done.returncode != 0:
        sys.exit("same-results: %s failed on %s:\n%s" % (binary, case, done.stdout[-3000:]))


def datasets(path):
    found = {}
    with h5py.File(path, "r") as f:
        for key in ("step", "time", "last_dt"):
            found["@" + key] = np.array(f.attrs[key])
        f.visititems(lambda name, obj: found.__setitem__(name, np.array(obj)) if isinstance(obj, h5py.Dataset) else None)
    return found


def timeseries(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    # wall times and the module timings differ from run to run; everything else must not
    keep = [i for i, name in enumerate(header) if not name.endswith("_seconds")]
    return [header[i] for i in keep], [[r[i] for i in keep] for r in rows]


def compare(a, b):
    differences = []
    da, db = datasets(os.path.join(a, "checkpoint.h5")), datasets(os.path.join(b, "checkpoint.h5"))
    for name in sorted(set(da) | set(db)):
        if name not in da or name not in db:
            differences.append("checkpoint: %s only in one" % name)
        elif da[name].shape != db[name].shape or not np.array_equal(da[name], db[name], equal_nan=da[name].dtype.kind == "f"):
            differences.append("checkpoint: %s differs" % name)
    ha, ra = timeseries(os.path.join(a, "timeseries.csv"))
    hb, rb = timeseries(os.path.join(b, "timeseries.csv"))
    if ha != hb:
        differences.append("timeseries: columns differ")
    elif ra != rb:
        rows = [i for i, (x, y) in enumerate(zip(ra, rb)) if x != y]
        differences.append("timeseries: %d of %d rows differ, first %s" % (len(rows) + abs(len(ra) - len(rb)), len(ra), rows[:1]))
    return differences, len(da), len(ra)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--keep", help="keep the runs under this folder")
    args = ap.parse_args()
    base = args.keep or tempfile.mkdtemp(prefix="same-results-")
    failed = False
    for name in args.cases:
        case, sets = CASES[name]
        a, b = os.path.join(base, name, "old"), os.path.join(base, name, "new")
        run(os.path.abspath(args.old), case, sets, a)
        run(os.path.abspath(args.new), case, sets, b)
        differences, n_sets, n_rows = compare(a, b)
        print("%-14s %s (%d checkpoint datasets, %d time-series rows)" % (name, "identical" if not differences else "DIFFERENT", n_sets, n_rows))
        for d in differences:
            print("    " + d)
        failed |= bool(differences)
    if not args.keep:
        subprocess.run(["rm", "-rf", base])
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
