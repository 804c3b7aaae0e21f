#!/usr/bin/env bash
# Paths never reach a shell (issue 40): a .geo body in a directory named
# "Bob's runs" and an output directory named "out';touch PWNED;'x ü" (a
# quote, a semicolon, a space, non-ASCII) mesh and run: exit status 0, the
# run's statistics written where asked, and no file PWNED anywhere (a shell
# would have run the touch). Then a .geo that gmsh cannot mesh: one line
# naming the file and gmsh's log, exit status 1.
# usage: paths.sh HYFRAC SOURCE_DIR
set -u
hyfrac="$1"
source_dir="$2"
source "$(dirname "$0")/script_common.sh"

mkdir "Bob's runs"
cp "$source_dir/tests/cube.geo" "Bob's runs/cube é.geo"
out="out';touch PWNED;'x ü"
sed -e "s#set Directory = .*#set Directory = $out#" \
    -e "s#set Mesh = cube.geo#set Mesh = Bob's runs/cube é.geo#" \
    "$source_dir/tests/geo_mesh.prm" > "Bob's runs/scene.prm"
"$hyfrac" "Bob's runs/scene.prm" > run.log 2>&1 \
  || fail "the run failed: $(tail -2 run.log)"
[ -s "$out/statistics.txt" ] || fail "no statistics in '$out'"
[ -z "$(find . -name PWNED)" ] || fail "a path reached a shell"
echo "meshed and ran in '$out': $(ls "$out/meshes" | tr '\n' ' ')"

printf 'this is not gmsh\n' > "Bob's runs/broken.geo"
sed -i "s#set Mesh = .*#set Mesh = Bob's runs/broken.geo#" "Bob's runs/scene.prm"
"$hyfrac" "Bob's runs/scene.prm" > broken.out 2> broken.err
status=$?
[ "$status" -eq 1 ] || fail "broken .geo: exit status $status"
[ "$(wc -l < broken.err)" -eq 1 ] || fail "broken .geo: $(cat broken.err)"
grep -q "Bob's runs/broken.geo: gmsh could not mesh this file (exit [1-9][0-9]*, see .*/meshes/cube.gmsh.log)" \
  broken.err || fail "broken .geo: $(cat broken.err)"
echo "broken .geo: $(cat broken.err)"

echo OK
