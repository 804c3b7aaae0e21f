#!/usr/bin/env bash
# A slave pressed into two or three surfaces at once (issue 35): besides
# its nearest segment, a slave touches each that makes a concave pair with
# it (doc/contact.md, "Wedges and corners").
#  - wedge: a groove of two rigid granite blocks (one element each, every
#    node fixed) turned by +-45 degrees about y, which meet only along the
#    line x = z = 0; gravity -z;
#  - corner: three rigid blocks whose faces x = 0, y = 0, z = 0 meet at the
#    origin, each pair only along an edge; gravity along -(1, 1, 1).
# The slaves:
#  - a debris particle: a tetrahedron of granite (1.06667e-8 m^3,
#    2.82667e-5 kg) that erodes at the first update (the element rule) into
#    a sphere of its inradius 3 V / A = 0.90716898 mm; its centroid 4 mm
#    above the groove's seam (0.3 mm to the side, so that it lands on one
#    face first), or at (2.9, 1.7, 1.5) mm in the corner, (x + y + z) /
#    sqrt 3 = 3.52184 mm from it along gravity. Touching each face by its
#    sphere, it rests with its centre sqrt 2 r above the groove's seam, or
#    sqrt 3 r from the corner along the diagonal: drops z0 of 2.71707 and
#    1.95058 mm;
#  - nodes: a granite cube of 4 mm (5 tetrahedra, 1.696e-4 kg) turned by 45
#    degrees about y, its lowest edge 0.1 mm above the seam, so that it
#    falls into the groove with two faces flush on the groove's faces and
#    its edge's nodes pinched in the seam; and the cube unturned, its
#    corner 0.1 mm from the corner of three along the diagonal, so that it
#    falls into it with three faces flush and its corner node pinched.
# Before, a point in the seam took one face at a time: the groove's
# particle slipped through the seam at 0.055 s, the cube's nodes sank into
# the faces and it stayed stuck with 47 % of its energy lost.
# Checked, over 2.9e4 to 8.6e4 steps (the issue asks for 1e4):
#  - elastic and frictionless (restitution 1, friction 0): the books close
#    to 1e-3 of the drop at every frame between contacts (during one the
#    leapfrog's measure of the energy is off by up to 1/2 k g1^2 (1/s - 1)
#    for a contact that starts at depth g1 a fraction s into a step: 0.8 %
#    of the drop at a frame in an impact; doc/contact.md), and the slave
#    never sinks below the seam by more than 1 um (the springs' depth under
#    the particle's weight is about 4e-10 m): gravity's work stays below
#    m g (z0 + 1e-6), z0 the drop to the seam; the cube, whose impact
#    is one of flush faces, leaves the groove again and rises to within
#    1 % of the drop (the vibration the impact leaves in the cube keeps a
#    few 1e-3: 0.2 % measured);
#  - restitution 0.5 and friction 0.5 (the particle; 0.3 in the corner,
#    where in the groove of two of its faces friction 0.5 would just hold
#    the sphere, 2 mu m g / sqrt 3 against m g / sqrt 3, short of the third
#    face): it comes to rest in the seam, pressed into both (all three)
#    faces by its sphere: its kinetic energy below 1e-12 of the drop,
#    gravity's work the drop within m g 1e-6, and no energy gained (the
#    books' error below +1e-3 of the drop).
# usage: contact_wedge.sh HYFRAC [MPIRUN -np N]
set -u
hyfrac="$1"
shift
launcher=("$@")
source "$(dirname "$0")/script_common.sh"

# A tetrahedron (gmsh 2.2) with the given four vertices (x y z each).
tetrahedron() {
  printf '$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n'
  printf '1 %s\n2 %s\n3 %s\n4 %s\n' "$1" "$2" "$3" "$4"
  printf '$EndNodes\n$Elements\n1\n1 4 2 1 1 1 2 3 4\n$EndElements\n'
}
# A rigid block: one element, every node fixed. $1 name, $2 lower corner,
# $3 upper corner, $4 rotation angle about y (degrees).
block() {
  printf '  subsection %s\n' "$1"
  printf '    set Box lower corner = %s\n    set Box upper corner = %s\n' "$2" "$3"
  printf '    set Box subdivisions = 1, 1, 1\n'
  printf '    set Rotation axis = 0, 1, 0\n    set Rotation angle = %s\n' "$4"
  printf '    subsection Boundary conditions\n'
  printf '      set Fixed velocity components = 0: xyz, 1: xyz, 2: xyz, 3: xyz, 4: xyz, 5: xyz\n'
  printf '    end\n    subsection Material\n      set Library material = granite\n'
  printf '    end\n  end\n'
}
# $1 name, $2 geometry (wedge | corner), $3 slave (particle | node),
# $4 restitution, $5 friction, $6 end time.
scene() {
  local gravity blocks names
  if [ "$2" = wedge ]; then
    gravity="0, 0, -9.81"
    names="left, right"
    blocks="$(block left "-0.05, -0.025, -0.05" "0, 0.025, 0" 45)
$(block right "0, -0.025, -0.05" "0.05, 0.025, 0" -45)"
  else
    gravity="-5.663806, -5.663806, -5.663806"
    names="floor, wallx, wally"
    blocks="$(block floor "0, 0, -0.05" "0.05, 0.05, 0" 0)
$(block wallx "-0.05, 0, 0" "0, 0.05, 0.05" 0)
$(block wally "0, -0.05, 0" "0.05, 0, 0.05" 0)"
  fi
  printf 'subsection Simulation\n  set End time = %s\n' "$6"
  printf '  set Gravity = %s\nend\n' "$gravity"
  printf 'subsection Output\n  set Directory = %s\n' "$1"
  printf '  set Frame interval = 1e-3\n  set Write frames = false\n'
  printf '  set Write snapshots = false\nend\n'
  printf 'subsection Contact\n  set Friction coefficient = %s\n' "$5"
  printf '  set Restitution coefficient = %s\nend\n' "$4"
  printf 'subsection Debris\n  set Surface friction coefficient = %s\n' "$5"
  printf '  set Surface restitution coefficient = %s\nend\n' "$4"
  printf 'subsection Fracture\n  set Conversion rule = element\nend\n'
  printf 'subsection Bodies\n  set Names = %s, grain\n%s\n' "$names" "$blocks"
  printf '  subsection grain\n'
  if [ "$3" = particle ]; then
    printf '    set Mesh = %s.msh\n' "$2"
    printf '    subsection Material\n      set Library material = granite\n'
    printf '      set Erosion time step = 1\n'
  elif [ "$2" = wedge ]; then
    printf '    set Box lower corner = -0.002, -0.002, -0.002\n'
    printf '    set Box upper corner = 0.002, 0.002, 0.002\n'
    printf '    set Box subdivisions = 1, 1, 1\n'
    printf '    set Rotation axis = 0, 1, 0\n    set Rotation angle = 45\n'
    printf '    set Translation = 0, 0, 0.0029284271\n'
    printf '    subsection Material\n      set Library material = granite\n'
  else
    printf '    set Box lower corner = 5.7735027e-5, 5.7735027e-5, 5.7735027e-5\n'
    printf '    set Box upper corner = 0.0040577350, 0.0040577350, 0.0040577350\n'
    printf '    set Box subdivisions = 1, 1, 1\n'
    printf '    subsection Material\n      set Library material = granite\n'
  fi
  printf '    end\n  end\nend\n'
}
tetrahedron "-0.0017 -0.002 0.003" "0.0023 -0.002 0.003" "0.0003 0.002 0.003" \
  "0.0003 0 0.007" > wedge.msh
tetrahedron "0.0009 0.0002 0.0005" "0.0049 0.0002 0.0005" \
  "0.0029 0.0042 0.0005" "0.0029 0.0022 0.0045" > corner.msh

# Runs scene $1 ($2 geometry, $3 slave, $4 restitution, $5 friction, $6
# end time) and prints: steps, the largest |balance error| of the frames
# between contacts (no spring compressed), the largest balance error, the
# largest gravity work, the last gravity work, the last kinetic energy and
# the least gravity work after the largest.
run() {
  scene "$@" > "$1.prm"
  "${launcher[@]}" "$hyfrac" "$1.prm" < /dev/null > "$1.log" 2>&1 \
    || fail "$1: $(tail -2 "$1.log")"
  local e w k c
  e=$(statistics_column "$1" "energy balance error (relative)")
  w=$(statistics_column "$1" "external work (J)")
  k=$(statistics_column "$1" "kinetic energy (J)")
  c=$(statistics_column "$1" "contact energy (J)")
  awk -v e="$e" -v w="$w" -v k="$k" -v c="$c" '!/^#/ {
      a = $e * $w; if (a < 0) a = -a; if ($c == 0 && a > big) big = a;
      if ($e * $w > high) high = $e * $w;
      if ($w > most) { most = $w; least = $w }
      if ($w < least) least = $w;
      steps = $2; last_w = $w; last_k = $k }
    END { printf "%d %.6g %.6g %.6g %.10g %.6g %.6g\n", steps, big, high,
      most, last_w, last_k, least }' "$1/statistics.txt"
}
g=9.81
checks=0
while read -r name geometry slave restitution friction end mass z0; do
  result="$(run "$name" "$geometry" "$slave" "$restitution" "$friction" "$end")" \
    || { echo "$result"; exit 1; }
  read -r steps big high most last_w last_k least <<< "$result"
  drop=$(awk -v m="$mass" -v z="$z0" -v g="$g" 'BEGIN { printf "%.10g", m * g * z }')
  floor=$(awk -v m="$mass" -v z="$z0" -v g="$g" \
    'BEGIN { printf "%.10g", m * g * (z + 1e-6) }')
  echo "$name: $steps steps; books within $big J between contacts (largest" \
    "error $high J) of a drop of $drop J; gravity's work at most $most J" \
    "(the seam: $drop J), then down to $least J"
  awk -v s="$steps" 'BEGIN { exit !(s >= 1e4) }' \
    || fail "$name: $steps steps, fewer than 1e4"
  awk -v w="$most" -v f="$floor" 'BEGIN { exit !(w <= f) }' \
    || fail "$name: the slave sank below the seam: gravity's work $most J > $floor J"
  if [ "$restitution" = 1 ]; then
    awk -v b="$big" -v d="$drop" 'BEGIN { exit !(b <= 1e-3 * d) }' \
      || fail "$name: books open by $big J, more than 1e-3 of $drop J"
    [ "$slave" = particle ] \
      || awk -v l="$least" -v d="$drop" 'BEGIN { exit !(l <= 1e-2 * d) }' \
      || fail "$name: no rebound: gravity's work at least $least J after the impact"
  else
    awk -v h="$high" -v d="$drop" 'BEGIN { exit !(h <= 1e-3 * d) }' \
      || fail "$name: energy gained: $high J, more than 1e-3 of $drop J"
    awk -v k="$last_k" -v d="$drop" 'BEGIN { exit !(k <= 1e-12 * d) }' \
      || fail "$name: not at rest: kinetic energy $last_k J"
    awk -v w="$last_w" -v d="$drop" -v f="$floor" \
      'BEGIN { exit !(w >= d - (f - d) && w <= f) }' \
      || fail "$name: at rest $last_w J of gravity's work, not in the seam ($drop J)"
  fi
  checks=$((checks + 1))
done << 'EOF'
wedge_elastic wedge particle 1 0 0.1 2.82667e-5 0.0027170693
wedge_dissipative wedge particle 0.5 0.5 0.2 2.82667e-5 0.0027170693
corner_elastic corner particle 1 0 0.15 2.82667e-5 0.0019505772
corner_dissipative corner particle 0.5 0.3 0.3 2.82667e-5 0.0019505772
wedge_node wedge node 1 0 0.01 1.696e-4 0.0001
corner_node corner node 1 0 0.01 1.696e-4 0.0001
EOF
[ "$checks" -eq 6 ] || fail "$checks of 6 scenes checked"
echo OK
