#!/usr/bin/env bash
# The contact benchmark of doc/performance.md (issue 5): eight stacked steel
# plates, 100,000 tetrahedra, 41,616 slave nodes, 300 steps, 1 and 2
# threads, with elastic elements (prm/benchmarks/contact_stack.prm, the
# cheapest elements and so the largest contact share) and with the full
# inelastic model (prm/benchmarks/contact_stack_full.prm). Prints hyfrac's
# step breakdown per run; "surface contact" is the search and the forces.
# Each case runs ROUNDS times (default 3; the development VM's speed moves
# by 20 % between runs) and ends with the median contact share.
set -euo pipefail
cd "$(dirname "$0")/../.."
hyfrac="${HYFRAC:-build/hyfrac}"
rounds="${ROUNDS:-3}"
for scene in contact_stack contact_stack_full; do
  for threads in 1 2; do
    shares=()
    for ((r = 0; r < rounds; ++r)); do
      line=$(DEAL_II_NUM_THREADS=$threads "$hyfrac" \
               "prm/benchmarks/$scene.prm" | grep "element-steps/s")
      echo "$scene threads=$threads: $line"
      shares+=("$(echo "$line" | sed 's/.*surface contact \([0-9.]*\) %.*/\1/')")
    done
    median=$(printf '%s\n' "${shares[@]}" | sort -g \
               | awk '{v[NR] = $1} END {print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2)}')
    echo "$scene threads=$threads: surface contact median ${median} % of ${rounds} runs"
  done
done
