#!/usr/bin/env bash
# The contact benchmark of doc/performance.md (issue 5), 300 steps each, on
# 1 and 2 threads: eight stacked steel plates, 100,000 tetrahedra, 41,616
# slave nodes, with elastic elements (prm/benchmarks/contact_stack.prm, the
# cheapest elements and so the largest contact share) and with the full
# inelastic model (prm/benchmarks/contact_stack_full.prm); and the scene the
# issue names, 100,000 intact tetrahedra and 50,021 slave nodes and
# particles: the full-model stack under a debris cloud that keeps it pressed
# (prm/benchmarks/contact_cloud.prm). Prints hyfrac's step breakdown per
# run; "surface contact" is the search, the forces and the charge of their
# work (timed as integration before session 23). Each case runs ROUNDS
# times (default 3; the development VM's speed moves by 20 % between runs)
# and ends with the median contact share. PASSES=one runs every scene with
# Contact/Passes = one instead of the default two. STEPS=n runs n steps
# instead of 300: the first step's full build (most of it the page faults of
# its fresh arrays) then weighs less, as in a production run.
set -euo pipefail
cd "$(dirname "$0")/../.."
hyfrac="${HYFRAC:-build/hyfrac}"
rounds="${ROUNDS:-3}"
passes="${PASSES:-two}"
steps="${STEPS:-300}"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for scene in contact_stack contact_stack_full contact_cloud; do
  prm="prm/benchmarks/$scene.prm"
  if [ "$passes" != two ] || [ "$steps" != 300 ]; then
    sed -e "s/^subsection Contact\$/subsection Contact\n  set Passes = $passes/" \
      -e "s/set Maximum number of steps = 300\$/set Maximum number of steps = $steps/" \
      "$prm" > "$scratch/$scene.prm"
    prm="$scratch/$scene.prm"
  fi
  for threads in 1 2; do
    shares=()
    for ((r = 0; r < rounds; ++r)); do
      line=$(DEAL_II_NUM_THREADS=$threads "$hyfrac" "$prm" \
               | grep "element-steps/s")
      echo "$scene threads=$threads passes=$passes steps=$steps: $line"
      shares+=("$(echo "$line" | sed 's/.*surface contact \([0-9.]*\) %.*/\1/')")
    done
    median=$(printf '%s\n' "${shares[@]}" | sort -g \
               | awk '{v[NR] = $1} END {print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2)}')
    echo "$scene threads=$threads passes=$passes steps=$steps: surface contact median ${median} % of ${rounds} runs"
  done
done
