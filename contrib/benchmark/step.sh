#!/usr/bin/env bash
# The step benchmarks of doc/performance.md, 101,400 tetrahedra, 400 steps,
# 1 and 2 threads:
#   elastic: prm/benchmarks/elastic_box.prm (hypoelastic steel at 10 m/s)
#   plastic: prm/benchmarks/plastic_box.prm (Johnson-Cook copper at 100 m/s)
# Prints the step breakdown per run and, per model, a line
# "<model>: <N> element-steps/s per core" (N from the 1-thread run).
set -euo pipefail
cd "$(dirname "$0")/../.."
hyfrac="${HYFRAC:-build/hyfrac}"
for model in elastic plastic; do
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
