#!/usr/bin/env bash
# hyfrac-surface when snapshots are missing (issue 40): the only frame asked
# for missing is one line naming the range and the directory, exit status
# 1 (it was a segmentation fault); a frame missing inside the range asked
# for is a warning naming it, and the others are reconstructed.
# usage: surface_frames.sh HYFRAC HYFRAC_SURFACE SOURCE_DIR
set -u
hyfrac="$1"
surface="$2"
source_dir="$3"
source "$(dirname "$0")/script_common.sh"
# The coarse plate's first 0.2 ms: snapshots 0 to 4, 50 us apart.
{ cat "$source_dir/prm/plate_coarse.prm"
  printf 'subsection Simulation\n  set End time = 2e-4\nend\n'
  printf 'subsection Output\n  set Directory = run\nend\n'; } > plate.prm
"$hyfrac" plate.prm > run.log 2>&1 || fail "run: $(tail -2 run.log)"
[ -f run/snapshots/snapshot-00004.h5 ] || fail "no snapshot 4: $(ls run/snapshots)"
rm run/snapshots/snapshot-00002.h5
frames() { # $1, $2: the first and last frame
  { cat plate.prm
    printf 'subsection Surface reconstruction\n'
    printf '  set First frame = %s\n  set Last frame = %s\nend\n' "$1" "$2"; } \
    > frames.prm
  "$surface" frames.prm > out 2> err
}
frames 2 2 && fail "frame 2 only: exit 0"
[ "$(cat err)" = "hyfrac-surface: error: Surface reconstruction: frames 2 to 2 asked for, but run/snapshots holds no snapshot in that range" ] \
  || fail "frame 2 only: $(cat err)"
echo "frame 2 only: $(cat err)"
frames 1 3 || fail "frames 1 to 3: $(cat err)"
grep -qx "hyfrac-surface: warning: snapshot 2 missing from run/snapshots: skipped" out \
  || fail "frames 1 to 3: no warning: $(cat out)"
grep -q "^hyfrac-surface: 2 frames of run; last frame 3" out \
  || fail "frames 1 to 3: $(cat out)"
[ -f run/surfaces/surface-00001.vtu ] && [ -f run/surfaces/surface-00003.vtu ] \
  || fail "frames 1 to 3: $(ls run/surfaces)"
echo "frames 1 to 3: $(head -1 out)"
echo OK
