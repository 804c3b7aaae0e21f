#!/usr/bin/env bash
# The reference for the MD benchmark of doc/performance.md (issue 4): LAMMPS
# (Debian's package, `apt-get install lammps`) on the same 202,612-particle
# fcc lattice as `md-benchmark` (37^3 cells of 4), a tabulated r^-12 pair
# potential whose cutoff (1.2 nearest-neighbour distances) takes the 12
# nearest neighbours, a neighbour list with skin 0.12 checked every step,
# NVE for 1000 steps, on 1 and 2 MPI ranks. The machine's speed moves by a
# quarter between days: run it beside `md-benchmark` to compare.
# Prints "lammps: <N> particle-steps/s per core" (N from the 1-rank run).
set -euo pipefail
if ! command -v lmp > /dev/null; then
  echo "md_lammps.sh: lmp not found (apt-get install lammps)" >&2
  exit 1
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
# U = 1e-3 (0.9 / r)^12 in Lennard-Jones units, nearest neighbours at 1.
awk 'BEGIN {
  n = 2000; lo = 0.5; hi = 1.2
  printf "R12\nN %d R %g %g\n\n", n, lo, hi
  for (i = 0; i < n; ++i) {
    r = lo + (hi - lo) * i / (n - 1); e = 1e-3 * (0.9 / r)^12
    printf "%d %.10g %.10g %.10g\n", i + 1, r, e, 12 * e / r
  }
}' > r12.table
cat > in.fcc << 'EOF'
units lj
atom_style atomic
lattice fcc 1.4142135623730951
region box block 0 37 0 37 0 37
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 0.02 12345
pair_style table linear 2000
pair_coeff 1 1 r12.table R12 1.2
neighbor 0.12 bin
neigh_modify every 1 delay 0 check yes
fix 1 all nve
timestep 0.005
thermo 500
run 1000
EOF
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
single=""
for ranks in 1 2; do
  log=$(mpirun -np "$ranks" lmp -in in.fcc -log none)
  loop=$(echo "$log" | grep "Loop time")
  builds=$(echo "$log" | grep "Neighbor list builds")
  seconds=$(echo "$loop" | awk '{print $4}')
  rate=$(awk -v s="$seconds" 'BEGIN { printf "%.3g", 202612 * 1000 / s }')
  per_core=$(awk -v s="$seconds" -v p="$ranks" \
               'BEGIN { printf "%.3g", 202612 * 1000 / s / p }')
  echo "ranks $ranks: $loop; $builds: $rate particle-steps/s ($per_core per core)"
  [ "$ranks" -eq 1 ] && single="$per_core"
done
echo "lammps: $single particle-steps/s per core"
