#!/usr/bin/env bash
# dem-ab.sh OLD NEW [ROUNDS] [STEPS] [PHASE] [THREADS]
#
# A/B comparison of two demvof builds on `demvof bench dem` (50,000 spheres), for a
# shared machine whose speed changes by up to 2x within minutes. Two measures:
#
#   alone:   the builds run one after the other, alternating, ROUNDS times each; the
#            maximum and the median throughput of each (noise only slows a run down).
#   sharing: the builds run at the same time pinned to the same core(s), so they see the
#            same machine state; the ratio of the CPU seconds of their timed steps
#            (the bench's cpu_s) is precise to about 1 % (the same build against itself
#            gives 0.99-1.01). It understates changes that save memory traffic, since
#            the two runs share the caches: use both.
#
# PHASE bed (default) reuses a settled bed from BED_STATE (default /tmp/bed50k.bin; the
# first run settles it, about 3 minutes, and writes it). Both builds must read the same
# checkpoint layout.
set -euo pipefail
old=$1 new=$2 rounds=${3:-5} steps=${4:-300} phase=${5:-bed} threads=${6:-1}
state=${BED_STATE:-/tmp/bed50k.bin}
args=(bench dem --particles 50000 --steps "$steps" --threads "$threads" --phase "$phase" --json)
[ "$phase" = bed ] && args+=(--bed-state "$state")
field() { python3 -c "import json,sys; print(json.load(sys.stdin)['benchmarks'][0]['$1'])"; }
[ "$phase" = bed ] && [ ! -f "$state" ] && "$old" "${args[@]}" > /dev/null  # settle once

echo "alone (particle-steps/s):"
for _ in $(seq "$rounds"); do
  for b in "$old" "$new"; do echo "$b $("$b" "${args[@]}" 2>/dev/null | field particle_steps_per_s)"; done
done | python3 -c '
import sys, statistics as st
d = {}
for line in sys.stdin:
    b, v = line.split(); d.setdefault(b, []).append(float(v))
(o, vo), (n, vn) = d.items()
for b, v in d.items(): print(f"  {b}: max {max(v):.3e} median {st.median(v):.3e}")
print(f"  new/old: max {max(vn) / max(vo):.3f} median {st.median(vn) / st.median(vo):.3f}")'

echo "sharing (CPU seconds of the timed steps):"
cores=0; [ "$threads" -gt 1 ] && cores=0-$((threads - 1))
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
for _ in $(seq "$rounds"); do
  taskset -c "$cores" "$old" "${args[@]}" 2>/dev/null | field cpu_s > "$tmp/old" &
  taskset -c "$cores" "$new" "${args[@]}" 2>/dev/null | field cpu_s > "$tmp/new" &
  wait
  echo "$(cat "$tmp/old") $(cat "$tmp/new")"
done | python3 -c '
import sys, statistics as st
r = []
for line in sys.stdin:
    o, n = map(float, line.split()); r.append(o / n); print(f"  old {o:.2f} s new {n:.2f} s: {o / n:.3f}")
print(f"  speed-up of new: median {st.median(r):.3f} (min {min(r):.3f}, max {max(r):.3f})")'
