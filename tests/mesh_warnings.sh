#!/usr/bin/env bash
# The set-up lines of a body's mesh (issue 40): each body's size, extent and
# element altitudes, and a warning where they look wrong: a box scaled to
# 100 km (coordinates in the wrong unit), and tests/sliver.msh, whose
# second tetrahedron is 3e-5 m high beside a first of 0.58 m (its altitude,
# 7e-3 of the geometric mean, sets the step of the whole run).
# usage: mesh_warnings.sh HYFRAC SOURCE_DIR
set -u
hyfrac="$1"
source_dir="$2"
source "$(dirname "$0")/script_common.sh"
cp "$source_dir/tests/sliver.msh" .
scene() { # $1: the body's mesh lines
  printf 'subsection Simulation\n  set End time = 0\nend\n'
  printf 'subsection Output\n  set Directory = out\nend\n'
  printf 'subsection Bodies\n  set Names = b\n  subsection b\n%s\n' "$1"
  printf '    subsection Material\n      set Library material = granite\n'
  printf '    end\n  end\nend\n'
}
scene "    set Mesh scale = 1e5" > huge.prm
"$hyfrac" huge.prm > huge.log 2>&1 || fail "huge: $(tail -2 huge.log)"
grep -q "hyfrac: body 'b': 40 tetrahedra, 27 nodes, 173205 m across" huge.log \
  || fail "huge: $(grep "body 'b'" huge.log)"
grep -q "hyfrac: warning: body 'b' (box) is 173205 m across: are its coordinates in metres (Mesh scale)?" \
  huge.log || fail "huge: no warning: $(cat huge.log)"
echo "huge: $(grep warning huge.log)"
scene "    set Mesh = sliver.msh" > sliver.prm
"$hyfrac" sliver.prm > sliver.log 2>&1 || fail "sliver: $(tail -2 sliver.log)"
grep -q "hyfrac: warning: body 'b' (.*sliver.msh): element 1 has an altitude of .* m, .* times below the typical .* m: it sets the time step of the whole run" \
  sliver.log || fail "sliver: no warning: $(cat sliver.log)"
echo "sliver: $(grep warning sliver.log)"
echo OK
