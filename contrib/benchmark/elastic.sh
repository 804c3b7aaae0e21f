#!/usr/bin/env bash
# The elastic-step benchmark of doc/performance.md: 101,400 tetrahedra, 400
# steps, with 1 and 2 threads. Prints, per thread count, the step breakdown
# and a line "elastic: <N> element-steps/s per core" (N from 1 thread).
set -euo pipefail
cd "$(dirname "$0")/../.."
hyfrac="${HYFRAC:-build/hyfrac}"
for threads in 1 2; do
  line=$(DEAL_II_NUM_THREADS=$threads "$hyfrac" prm/benchmarks/elastic_box.prm \
         | grep "element-steps/s")
  echo "threads=$threads: $line"
  rate=$(echo "$line" | sed -E 's/.*s: ([0-9.e+]+) element-steps.*/\1/')
  per_core=$(awk -v r="$rate" -v t="$threads" 'BEGIN { printf "%.3g", r / t }')
  [ "$threads" -eq 1 ] && single="$per_core"
  echo "  per core: $per_core"
done
echo "elastic: $single element-steps/s per core"
