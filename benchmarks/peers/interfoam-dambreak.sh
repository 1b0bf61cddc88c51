#!/usr/bin/env bash
# interfoam-dambreak.sh [NX] [NP] -- OpenFOAM v1912 interFoam (Debian package
# openfoam) on the dam break of `demvof bench fluid`. README.md beside this script
# has the details.
#
# Case (interfoam-dambreak/): Martin & Moyce (1952) in 3D, water and air, laminar.
# a = 0.05715 m; a box 5a (x) x a (y) x 2.5a (z), walls on five sides, open top;
# the water column fills x < a, z < 2a over the whole width, at rest at t = 0.
# Uniform cubic cells NX x NX/5 x NX/2, dx = 5a/NX (NX a multiple of 10; the
# default 100 gives 100,000 cells, 20 across the column). Numerics of the damBreak
# tutorial (PIMPLE: 1 outer, 3 pressure correctors, no momentum predictor; MULES
# with semi-implicit correction, cAlpha 1), time step adjusted to
# maxCo = maxAlphaCo = 0.5.
#
# Arguments and environment:
#   NX (arg 1)     cells along x (default 100)
#   NP (arg 2)     MPI ranks (default 1; above 1: decomposePar into NP slabs
#                  along x, then mpirun interFoam -parallel)
#   END_TIME       simulated end time in s (default 0.25)
#   SAMPLE_EVERY   sample the floor line every this many steps (default 1)
#   WORK_ROOT      parent of the case folder (default ${TMPDIR:-/tmp})
#   RESULTS_DIR    where the solver log and the front CSV go
#                  (default ${TMPDIR:-/tmp}/peers-results)
#
# Timing: wall-clock time of the interFoam command alone, its start-up (reading
# mesh and fields) included; blockMesh, setFields and decomposePar are not.
# Steps: the "Time = " lines of its log.
#
# Last line (the numbers to compare):
#   cells=C steps=S wall_s=W cell_steps_per_s=X      with X = C * S / W
# Front CSV, RESULTS_DIR/dambreak_front_NX<NX>_np<NP>.csv, columns
#   t_s, T = t sqrt(2g/a), x_front_m, Z = x_front/a, Z_cell
# from alpha.water in the floor cells (z = dx/2) at mid-width: the last cell
# centre with alpha > 0.5 (Z_cell = its x / a), moved on to where alpha falls
# through 0.5 by linear interpolation towards the next cell (x_front, Z).
set -euo pipefail

NX=${1:-${NX:-100}}
NP=${2:-${NP:-1}}
END_TIME=${END_TIME:-0.25}
SAMPLE_EVERY=${SAMPLE_EVERY:-1}
WORK_ROOT=${WORK_ROOT:-${TMPDIR:-/tmp}}
RESULTS_DIR=${RESULTS_DIR:-${TMPDIR:-/tmp}/peers-results}

for v in NX NP SAMPLE_EVERY; do
    [[ ${!v} =~ ^[1-9][0-9]*$ ]] || { echo "interfoam-dambreak.sh: $v must be a positive integer (got '${!v}')" >&2; exit 2; }
done
(( NX % 10 == 0 )) || { echo "interfoam-dambreak.sh: NX must be a multiple of 10 (got $NX)" >&2; exit 2; }
[[ $END_TIME =~ ^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$ ]] || {
    echo "interfoam-dambreak.sh: END_TIME must be a number (got '$END_TIME')" >&2; exit 2; }

SELF_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
TEMPLATE=$SELF_DIR/interfoam-dambreak
[ -d "$TEMPLATE/system" ] || { echo "interfoam-dambreak.sh: case template $TEMPLATE missing" >&2; exit 1; }

# OpenFOAM's environment. Debian's bashrc is not clean under 'set -eu' and prints
# foamEtcFile complaints that do no harm, so it is sourced quietly and leniently.
set +eu +o pipefail
# shellcheck disable=SC1090,SC1091
source "${FOAM_BASHRC:-/usr/share/openfoam/etc/bashrc}" >/dev/null 2>&1
set -eu -o pipefail
command -v interFoam >/dev/null || {
    echo "interfoam-dambreak.sh: interFoam not found (Debian: apt-get install openfoam)" >&2; exit 1; }

A=0.05715
NY=$((NX / 5))
NZ=$((NX / 2))
CELLS=$((NX * NY * NZ))
# cell size and the floor sampling line (cell centres of the bottom layer, row ny/2)
read -r DX SX0 SX1 SY SZ < <(awk -v a="$A" -v nx="$NX" -v ny="$NY" 'BEGIN {
    dx = 5 * a / nx
    printf "%.10g %.10g %.10g %.10g %.10g\n", dx, dx / 2, 5 * a - dx / 2, (int(ny / 2) + 0.5) * dx, dx / 2 }')

CASE=$WORK_ROOT/demvof-peer-interfoam-NX${NX}-np${NP}
rm -rf "$CASE"
mkdir -p "$CASE" "$RESULTS_DIR"
cp -r "$TEMPLATE/0" "$TEMPLATE/constant" "$TEMPLATE/system" "$CASE/"
cd "$CASE"
mv 0/alpha.water.orig 0/alpha.water
cat > system/benchParameters <<EOF
// written by interfoam-dambreak.sh
nx              $NX;
ny              $NY;
nz              $NZ;
nProcs          $NP;
tEnd            $END_TIME;
sampleEvery     $SAMPLE_EVERY;
sampleX0        $SX0;
sampleX1        $SX1;
sampleY         $SY;
sampleZ         $SZ;
EOF

# a preparation step; its log is shown if it fails
prep() {
    local tool=$1; shift
    "$tool" "$@" > "log.$tool" 2>&1 || {
        echo "interfoam-dambreak.sh: $tool failed, end of $CASE/log.$tool:" >&2
        tail -n 30 "log.$tool" >&2; exit 1; }
}

echo "# case $CASE: ${NX} x ${NY} x ${NZ} = $CELLS cells, dx = $DX m, $NP rank(s), to t = $END_TIME s"
prep blockMesh
prep setFields
SOLVER=(interFoam)
if (( NP > 1 )); then
    prep decomposePar
    SOLVER=(mpirun --allow-run-as-root --oversubscribe -np "$NP" interFoam -parallel)
fi

echo "# ${SOLVER[*]}"
start=$(date +%s.%N)
if ! "${SOLVER[@]}" > log.interFoam 2>&1; then
    echo "interfoam-dambreak.sh: interFoam failed, end of $CASE/log.interFoam:" >&2
    tail -n 40 log.interFoam >&2; exit 1
fi
stop=$(date +%s.%N)
grep -q '^End' log.interFoam || {
    echo "interfoam-dambreak.sh: interFoam did not reach End:" >&2; tail -n 40 log.interFoam >&2; exit 1; }

STEPS=$(grep -c '^Time = ' log.interFoam)
WALL=$(awk -v a="$start" -v b="$stop" 'BEGIN { printf "%.2f", b - a }')
cp log.interFoam "$RESULTS_DIR/log.interFoam.NX${NX}_np${NP}"

# ---- surge front against time, from the floor samples -------------------------
# postProcessing/floorFront/<time>/floor_alpha.water.xy: rows "x alpha"
CSV=$RESULTS_DIR/dambreak_front_NX${NX}_np${NP}.csv
{
    echo "# interFoam v1912, 3D dam break, NX=$NX (dx=$DX m), NP=$NP; a=$A m, g=9.81 m/s2"
    echo "t_s,T,x_front_m,Z,Z_cell"
    echo "0,0,$A,1,1"      # t = 0: the column's face at x = a
    for f in postProcessing/floorFront/*/floor_alpha.water.xy; do
        [ -f "$f" ] || continue
        t=${f#postProcessing/floorFront/}; t=${t%%/*}
        # (+0 makes awk read values such as 1e-310 as numbers)
        awk -v t="$t" -v a="$A" '
            /^#/ || NF < 2 { next }
            { n++; x[n] = $1 + 0; al[n] = $2 + 0 }
            END {
                k = 0
                for (i = 1; i <= n; i++) if (al[i] > 0.5) k = i
                if (k == 0) exit
                xf = x[k]
                if (k < n && al[k + 1] < 0.5)
                    xf += (al[k] - 0.5) / (al[k] - al[k + 1]) * (x[k + 1] - x[k])
                printf "%s,%.6g,%.6g,%.6g,%.6g\n", t, t * sqrt(2 * 9.81 / a), xf, xf / a, x[k] / a
            }' "$f"
    done | sort -t, -k1,1g
} > "$CSV"

awk '/^Time = / { t = $3 }
     /^ExecutionTime/ { if (first == "") first = $3; last = $0 }
     END { printf "# reached t = %s s; solver clock: %s; first step done at ExecutionTime = %s s\n", t, last, first }' log.interFoam
echo "# front CSV: $CSV ($(($(wc -l < "$CSV") - 2)) rows)"
awk -v c="$CELLS" -v s="$STEPS" -v w="$WALL" \
    'BEGIN { printf "cells=%d steps=%d wall_s=%s cell_steps_per_s=%.4g\n", c, s, w, c * s / w }'
