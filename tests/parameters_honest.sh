#!/usr/bin/env bash
# Parameters honest (issue 40): the library never overrides what the file
# sets, however it was set (SET in upper case, in an included file, or read
# back from a run's parameters.json); and what deal.II would accept silently
# or report without a line is one line naming file and line, exit status 1:
# an empty file, a directory, an include cycle, an 'end' too many, a
# subsection never closed, a body name without its subsection, a body
# without a material; an entry set twice is a warning naming both lines.
# A byte-order mark is read past (refused in an included file), and broken
# JSON and XML are named by file and line.
# usage: parameters_honest.sh HYFRAC
set -u
hyfrac="$1"
source "$(dirname "$0")/script_common.sh"

# A granite cube (library density 2650) with its density set by the file.
scene() { # $1: how the density is set (a line inside the Material)
  cat <<PRM
subsection Simulation
  set End time = 0
end
subsection Output
  set Directory = out
end
subsection Bodies
  set Names = cube
  subsection cube
    set Box upper corner = 0.1, 0.1, 0.1
    subsection Material
      set Library material = granite
      $1
    end
  end
end
PRM
}
density_used() {
  "$hyfrac" "$1" > run.log 2>&1 || fail "$1: $(tail -2 run.log)"
  sed -n 's/^ *set Density *= *//p' out/parameters.prm
}

scene "SET Density = 1234" > upper.prm
[ "$(density_used upper.prm)" = 1234 ] || fail "SET: the library won"
printf 'set Density = 1234\n' > density.prm
scene "include density.prm" > included.prm
[ "$(density_used included.prm)" = 1234 ] || fail "include: the library won"
cp out/parameters.json again.json
[ "$(density_used again.json)" = 1234 ] || fail "parameters.json: the library won"
echo "SET, include, JSON: the file's density 1234 kept against granite's 2650"

refused() { # $1: file, $2: the message expected
  "$hyfrac" "$1" > /dev/null 2> err
  local status=$?
  [ "$status" -eq 1 ] || fail "$1: exit status $status"
  [ "$(wc -l < err)" -eq 1 ] || fail "$1: $(cat err)"
  grep -qF -- "$2" err || fail "$1: $(cat err), expected: $2"
  echo "$1: $(cat err)"
}
: > empty.prm
refused empty.prm "hyfrac: error: empty.prm: holds no parameters"
mkdir adirectory.prm
refused adirectory.prm "hyfrac: error: adirectory.prm: is a directory, not a parameter file"
printf 'include b.prm\n' > a.prm
printf 'subsection Simulation\n  set End time = 0\nend\ninclude a.prm\n' > b.prm
refused a.prm "hyfrac: error: b.prm:4: the include of 'a.prm' is a cycle"
scene "set Density = 1234" | sed 's/^  set End time = 0/  set End time = 1\n  set End time = 0/' > twice.prm
"$hyfrac" twice.prm > twice.log 2>&1 || fail "twice.prm: $(tail -2 twice.log)"
grep -qF "hyfrac: warning: twice.prm:3: parameter 'Simulation/End time' is set a second time (first at twice.prm:2); the later value counts" \
  twice.log || fail "twice.prm: $(head -2 twice.log)"
grep -q "0 steps" twice.log || fail "twice.prm: the later value did not count"
echo "twice.prm: $(grep warning twice.log)"
{ scene "set Density = 1234"; echo end; } > extra_end.prm
refused extra_end.prm "hyfrac: error: extra_end.prm:17: 'end' without a subsection to close"
scene "set Density = 1234" | head -n -1 > unclosed.prm
refused unclosed.prm "hyfrac: error: unclosed.prm:7: subsection 'Bodies' is never closed"
scene "set Density = 1234" | sed 's/set Names = cube/set Names = cube, ball/' > no_ball.prm
refused no_ball.prm "no_ball.prm:8: parameter 'Bodies/Names': lists 'ball', but the file has no subsection Bodies/ball"
scene "" | sed '/subsection Material/,/^    end/d' > no_material.prm
refused no_material.prm "no_material.prm:8: parameter 'Bodies/Names': body 'cube' has no subsection Bodies/cube/Material"
# A UTF-8 byte-order mark (as some editors write) is read past; in an
# included file, which deal.II reads itself, it is refused by name.
{ printf '\xef\xbb\xbf'; scene "set Density = 1234"; } > bom.prm
[ "$(density_used bom.prm)" = 1234 ] || fail "bom.prm: not read"
echo "bom.prm: read past the byte-order mark"
printf '\xef\xbb\xbfset Density = 1234\n' > bom_density.prm
scene "include bom_density.prm" > bom_include.prm
refused bom_include.prm "hyfrac: error: bom_density.prm:1: starts with a UTF-8 byte-order mark, which an included file cannot have: save it without"
# JSON and XML: Boost's reader's line, as file:line.
printf '{"Bodies": {"Names": "b",\n' > broken.json
refused broken.json "hyfrac: error: broken.json:2: The provided JSON file is not valid."
printf '<?xml version="1.0"?><ParameterHandler><Bodies>' > broken.xml
refused broken.xml "hyfrac: error: broken.xml:1: unexpected end of data"
echo OK
