#!/usr/bin/env bash
# The contact benchmark of doc/performance.md (issue 5): eight stacked steel
# plates, 100,000 tetrahedra, 41,616 slave nodes, 300 steps, 1 and 2
# threads (prm/benchmarks/contact_stack.prm). Prints hyfrac's step
# breakdown per run; "surface contact" is the search and the forces.
set -euo pipefail
cd "$(dirname "$0")/../.."
hyfrac="${HYFRAC:-build/hyfrac}"
for threads in 1 2; do
  line=$(DEAL_II_NUM_THREADS=$threads "$hyfrac" \
           prm/benchmarks/contact_stack.prm | grep "element-steps/s")
  echo "threads=$threads: $line"
done
