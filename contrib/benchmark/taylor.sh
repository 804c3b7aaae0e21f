#!/usr/bin/env bash
# Run time against error on the Taylor bar (prm/benchmarks/taylor_bar.prm):
# cylinder refinements 0 to 3 (240 to 122,880 tetrahedra), each with the
# averaged-nodal-pressure and the plain tetrahedron, on all cores. Writes
# doc/taylor_study.md (table) and doc/taylor_study.png (wall time against the
# errors of final length and footprint diameter, experiment: 16.2 mm and
# 13.56 mm). About 3 minutes on 2 cores. Needs python3-vtk9, python3-numpy
# and python3-matplotlib (Debian).
#   TAYLOR_LEVELS="0 1 2"  to run fewer levels.
set -euo pipefail
cd "$(dirname "$0")/../.."
hyfrac="${HYFRAC:-build/hyfrac}"
levels="${TAYLOR_LEVELS:-0 1 2 3}"
work=output/taylor_study
mkdir -p "$work"
results="$work/results.txt"
: > "$results"
for tet in "averaged nodal pressure" "plain"; do
  tag=$([ "$tet" = plain ] && echo plain || echo nodal)
  for level in $levels; do
    dir="$work/${tag}_$level"
    sed -e "s|set Refinements = .*|set Refinements = $level|" \
        -e "s|set Tetrahedron = .*|set Tetrahedron = $tet|" \
        -e "s|set Directory = .*|set Directory = $dir|" \
        prm/benchmarks/taylor_bar.prm > "$work/${tag}_$level.prm"
    start=$(date +%s.%N)
    summary=$("$hyfrac" "$work/${tag}_$level.prm" | tail -1)
    end=$(date +%s.%N)
    wall=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.2f", b - a }')
    steps=$(echo "$summary" | sed -E 's/hyfrac: ([0-9]+) steps.*/\1/')
    echo "$tag $level $wall $steps $dir" >> "$results"
    echo "$tag level $level: $wall s, $steps steps"
  done
done
/usr/bin/python3 contrib/benchmark/taylor_study.py "$results" doc/taylor_study
