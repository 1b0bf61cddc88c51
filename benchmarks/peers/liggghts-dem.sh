#!/usr/bin/env bash
# liggghts-dem.sh [N] [NP] -- LIGGGHTS 3.8 (Debian package liggghts) on the workload
# of `demvof bench dem`. README.md beside this script has the details.
#
# Case (liggghts-dem/in.dem): N spheres of d = 2 mm, rho = 1200 kg/m3, Hertz +
# tangential history + CDT rolling friction, E = 1e6 Pa, nu = 0.25, e = 0.5,
# mu = 0.5, mu_r = 0.01, in a 0.19 x 0.19 x 0.25 m box of six walls, gravity -z.
#
# Timed phases, each NBENCH steps at dt = 5e-6 s:
#   dilute  all N spheres placed at random, at rest, at solid fraction 0.04 in a
#           block on the floor (below z = 0.149 m for N = 50,000); the first
#           steps of their fall
#   bed     the same spheres after settling at dt = 2e-5 s until v_rms < 5 mm/s
#           (settling is not timed); run NREP_BED times in a row
# One process runs insertion, dilute, settling and the bed runs. NREP_DILUTE - 1
# further processes run insertion and the dilute phase only (same seeds, so the
# same work) to give the dilute phase repeats too.
#
# Arguments and environment:
#   N (arg 1)      spheres (default 50000)
#   NP (arg 2)     MPI ranks (default 1; above 1: mpirun, domain split in x and y)
#   NBENCH         steps of each timed run (default 2000)
#   NREP_DILUTE    dilute repeats (default 3)
#   NREP_BED       bed repeats (default 3)
#   WORK_ROOT      parent of the run folder (default ${TMPDIR:-/tmp})
#   RESULTS_DIR    where the logs are copied (default ${TMPDIR:-/tmp}/peers-results)
#   LIGGGHTS       the executable (default: liggghts on PATH)
#   LIGGGHTS_VARS  more "-var NAME VALUE" pairs for in.dem, e.g. "-var rollmodel epsd2"
#
# Timing: LIGGGHTS' own "Loop time" of each timed run: the time-stepping loop,
# neighbour rebuilds included; the run's set-up, insertion and settling are not.
# The reported wall_s is the median over a phase's repeats.
#
# Last two lines (the numbers to compare):
#   phase=dilute particles=N steps=S wall_s=W particle_steps_per_s=X
#   phase=bed particles=N steps=S wall_s=W particle_steps_per_s=X
# with X = N * S / W; '#' lines before them give each repeat and the mean number
# of particle-particle contacts per sphere at the end of the timed run.
set -euo pipefail

N=${1:-${N:-50000}}
NP=${2:-${NP:-1}}
NBENCH=${NBENCH:-2000}
NREP_DILUTE=${NREP_DILUTE:-3}
NREP_BED=${NREP_BED:-3}
WORK_ROOT=${WORK_ROOT:-${TMPDIR:-/tmp}}
RESULTS_DIR=${RESULTS_DIR:-${TMPDIR:-/tmp}/peers-results}
LIGGGHTS=${LIGGGHTS:-liggghts}
LIGGGHTS_VARS=${LIGGGHTS_VARS:-}

for v in N NP NBENCH NREP_DILUTE NREP_BED; do
    [[ ${!v} =~ ^[1-9][0-9]*$ ]] || { echo "liggghts-dem.sh: $v must be a positive integer (got '${!v}')" >&2; exit 2; }
done
command -v "$LIGGGHTS" >/dev/null || {
    echo "liggghts-dem.sh: '$LIGGGHTS' not found (Debian: apt-get install liggghts)" >&2; exit 1; }

SELF_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
DECK=$SELF_DIR/liggghts-dem/in.dem
[ -f "$DECK" ] || { echo "liggghts-dem.sh: input deck $DECK missing" >&2; exit 1; }

RUN_DIR=$WORK_ROOT/demvof-peer-liggghts-N${N}-np${NP}
rm -rf "$RUN_DIR"
mkdir -p "$RUN_DIR" "$RESULTS_DIR"
cp "$DECK" "$RUN_DIR/in.dem"
cd "$RUN_DIR"

LAUNCH=("$LIGGGHTS")
if (( NP > 1 )); then
    LAUNCH=(mpirun --allow-run-as-root --oversubscribe -np "$NP" "$LIGGGHTS")
fi
# shellcheck disable=SC2206  # LIGGGHTS_VARS is split into words on purpose
DECK_ARGS=(-in in.dem -var N "$N" -var nbench "$NBENCH" $LIGGGHTS_VARS)

# One LIGGGHTS process; $1 names its log, the rest are more arguments.
# Its screen output goes to a file: LIGGGHTS 3.8 crashes in insert/pack with
# '-screen none'.
liggghts_run() {
    local log=$1; shift
    echo "# ${LAUNCH[*]} ${DECK_ARGS[*]} $* -log $log"
    if ! "${LAUNCH[@]}" "${DECK_ARGS[@]}" "$@" -log "$log" -screen "$log.screen"; then
        echo "liggghts-dem.sh: LIGGGHTS failed, end of $RUN_DIR/$log:" >&2
        tail -n 30 "$log" >&2 || true
        exit 1
    fi
    if ! grep -q '^FINISHED' "$log"; then
        echo "liggghts-dem.sh: $RUN_DIR/$log does not end with FINISHED:" >&2
        tail -n 30 "$log" >&2
        exit 1
    fi
}

echo "# run folder $RUN_DIR"
logs_dilute=()
for ((k = 2; k <= NREP_DILUTE; k++)); do
    liggghts_run "log.dilute$k" -var fullrun 0
    logs_dilute+=("log.dilute$k")
done
start=$(date +%s.%N)
liggghts_run log.full -var fullrun 1 -var nrepbed "$NREP_BED"
stop=$(date +%s.%N)
for f in log.full "${logs_dilute[@]}"; do
    cp "$f" "$RESULTS_DIR/liggghts-$f-N${N}-np${NP}"
done

# what happened outside the timed runs
awk '/^(INSERTED|SETTLED|WARNING)/ && !seen[$0]++ { print "# " $0 }
     /^SETTLE / { last = $0 }
     END { if (last != "") print "# last settling chunk: " last }' log.full
awk -v a="$start" -v b="$stop" -v r="$NREP_BED" \
    'BEGIN { printf "# whole run: %.1f s (insertion, dilute, settling, %d bed run(s))\n", b - a, r }'

# One row per timed run of phase $1 in the logs that follow:
#   loop_s procs steps atoms coordination
timed_runs() {
    local phase=$1; shift
    awk -v want="$phase" '
        $1 == "BENCH_BEGIN" { inside = ($2 == want); loop = ""; next }
        inside && /^Loop time of / { loop = $4 " " $6 " " $9 " " $12 }
        inside && $1 == "BENCH_END" && $2 == want {
            c = $3; sub(/^coordination=/, "", c)
            if (loop != "") print loop, c
            inside = 0
        }' "$@"
}

for phase in dilute bed; do
    if [ "$phase" = dilute ]; then
        timed_runs dilute log.full "${logs_dilute[@]}" > "runs.$phase"
    else
        timed_runs bed log.full > "runs.$phase"
    fi
    [ -s "runs.$phase" ] || { echo "liggghts-dem.sh: no timed $phase run in the logs" >&2; exit 1; }
    # median of the loop times; procs, steps and atoms are the same in every row
    sort -g -k1,1 "runs.$phase" | awk -v phase="$phase" '
        { t[NR] = $1; procs = $2; steps = $3; atoms = $4; coord = coord " " $5 }
        END {
            med = (NR % 2) ? t[(NR + 1) / 2] : (t[NR / 2] + t[NR / 2 + 1]) / 2
            s = ""; for (i = 1; i <= NR; i++) s = s sprintf(" %.3f", t[i])
            printf "# %s: %d run(s) on %d proc(s), loop times (sorted):%s s; contacts per sphere:%s\n",
                   phase, NR, procs, s, coord
            printf "phase=%s particles=%d steps=%d wall_s=%.3f particle_steps_per_s=%.4g\n",
                   phase, atoms, steps, med, atoms * steps / med
        }'
done
