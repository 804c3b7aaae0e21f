#!/usr/bin/env bash
# Bodies that start inside each other (issue 40): refused on 1 and 2 ranks
# with one line naming both bodies and the depth, warned when allowed, and
# bodies that only touch accepted. The depth is the exact distance of the
# deepest boundary node from the other body's boundary surface: a box
# [0.4, 0.5]^3 inside a box [0, 1]^3 has its corner (0.5, 0.5, 0.5) 0.5 m
# from every face of the big box (any other distance measure, to the
# nearest node or to the faces' planes unclipped, gives another number or
# none).
# usage: initial_overlap.sh HYFRAC MPIRUN
set -u
hyfrac="$1"
mpirun="$2"
source "$(dirname "$0")/script_common.sh"
scene() { # $1: b's upper corner, $2: b's translation, $3: contact lines
  printf 'subsection Simulation\n  set End time = 0\nend\n'
  printf 'subsection Output\n  set Directory = out\nend\n'
  printf 'subsection Contact\n%s\nend\n' "$3"
  printf 'subsection Bodies\n  set Names = a, b\n'
  printf '  subsection a\n    set Box upper corner = 1, 1, 1\n'
  printf '    subsection Material\n      set Library material = granite\n'
  printf '    end\n  end\n'
  printf '  subsection b\n    set Box upper corner = %s\n' "$1"
  printf '    set Translation = %s\n' "$2"
  printf '    subsection Material\n      set Library material = granite\n'
  printf '    end\n  end\nend\n'
}
expect="hyfrac: error: inside.prm: body 'b' starts 0.5 m inside body 'a' (its node at 0.5 0.5 0.5; more than 2.88675e-05 m, a thousandth of the smallest element altitude): move them apart, or set Contact/Allow initial penetration = true"
scene "0.1, 0.1, 0.1" "0.4, 0.4, 0.4" "" > inside.prm
for ranks in 1 2; do
  rm -rf out
  "$mpirun" -np $ranks "$hyfrac" inside.prm > inside.out 2> inside.err \
    && fail "inside on $ranks ranks: exit 0"
  # mpirun adds its own lines about the exit status.
  [ "$(grep '^hyfrac' inside.err)" = "$expect" ] \
    || fail "inside on $ranks ranks: $(cat inside.err)"
  echo "inside, $ranks rank(s): $(grep '^hyfrac' inside.err)"
done
scene "0.1, 0.1, 0.1" "0.4, 0.4, 0.4" "  set Allow initial penetration = true" \
  > allowed.prm
rm -rf out
"$hyfrac" allowed.prm > allowed.log 2>&1 || fail "allowed: $(tail -2 allowed.log)"
grep -q "hyfrac: warning: body 'b' starts 0.5 m inside body 'a' .*: allowed (Contact/Allow initial penetration)" \
  allowed.log || fail "allowed: no warning: $(cat allowed.log)"
echo "allowed: $(grep warning allowed.log)"
# b stacked on a, face to face, its nodes on a's top face (depth 0).
scene "1, 1, 1" "0, 0, 1" "" > touching.prm
rm -rf out
"$hyfrac" touching.prm > touching.log 2>&1 \
  || fail "touching: $(tail -2 touching.log)"
grep -q "warning" touching.log && fail "touching: $(grep warning touching.log)"
echo OK
