#!/usr/bin/env bash
# The step benchmarks of doc/performance.md: a box of 101,400 tetrahedra
# hitting a frictional floor, 400 steps, no frames, 1 and 2 threads. The
# scenes add one part of the material at a time, so the cost of each part
# shows (a scene pays only for what it uses):
#   elastic: prm/benchmarks/elastic_box.prm (hypoelastic steel at 10 m/s)
#   plastic: prm/benchmarks/plastic_box.prm (Johnson-Cook copper at 100 m/s,
#            linear equation of state, bulk viscosity)
#   damage:  prm/benchmarks/damage_box.prm  (the same with Johnson-Cook damage)
#   full:    prm/benchmarks/full_box.prm    (the same with Mie-Grueneisen and
#            the averaged-nodal-pressure tetrahedron)
# Prints the step breakdown per run and, per scene, a line
# "<scene>: <N> element-steps/s per core" (N from the 1-thread run).
set -euo pipefail
cd "$(dirname "$0")/../.."
hyfrac="${HYFRAC:-build/hyfrac}"
for model in elastic plastic damage full; do
  single=""
  for threads in 1 2; do
    line=$(DEAL_II_NUM_THREADS=$threads "$hyfrac" \
             prm/benchmarks/${model}_box.prm | grep "element-steps/s")
    echo "$model, threads=$threads: $line"
    rate=$(echo "$line" | sed -E 's/.*s: ([0-9.e+]+) element-steps.*/\1/')
    per_core=$(awk -v r="$rate" -v t="$threads" 'BEGIN { printf "%.3g", r / t }')
    [ "$threads" -eq 1 ] && single="$per_core"
  done
  echo "$model: $single element-steps/s per core"
done
