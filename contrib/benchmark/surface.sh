#!/usr/bin/env bash
# The reconstruction benchmark of doc/performance.md (issue 6): the vase
# (prm/vase.prm, 39.6K tetrahedra) run for the first END_TIME seconds
# (default 2e-3: 51 frames, some minutes), then hyfrac-surface on one
# thread over its last ten frames. Prints the mean time per frame of the
# splitting, of the CGAL surfaces, and with reading and writing the files,
# from surfaces/log.txt. With KEEP=1 an earlier run's snapshots are reused.
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${BUILD:-build}"
end_time="${END_TIME:-2e-3}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
directory="$PWD/output/benchmark_vase"
sed -e "s|set End time = 26e-3|set End time = $end_time|" \
    -e "s|set Directory = output/vase|set Directory = $directory|" \
    prm/vase.prm > "$work/vase.prm"
cp prm/vase.geo prm/vase.msh "$work/"
if [ "${KEEP:-0}" != 1 ] || [ ! -d "$directory/snapshots" ]; then
  "$build/hyfrac" "$work/vase.prm" | tail -1
fi
last=$(ls "$directory/snapshots" | sed -n 's/snapshot-0*\([0-9][0-9]*\)\.h5/\1/p' \
         | sort -n | tail -1)
first=$(( last > 9 ? last - 9 : 0 ))
cat >> "$work/vase.prm" <<PRM
subsection Surface reconstruction
  set First frame = $first
  set Number of threads = 1
end
PRM
"$build/hyfrac-surface" "$work/vase.prm"
awk '!/^#/ { n++; split_s += $11; cgal += $12; total += $13;
             tris += $5; parts += $4 }
     END { printf "frames %d: %.0f particles, %.0f triangles; per frame: " \
                  "splitting %.3f s, CGAL surfaces %.3f s, " \
                  "with reading and writing %.3f s\n",
                  n, parts / n, tris / n, split_s / n, cgal / n, total / n }' \
  "$directory/surfaces/log.txt"
