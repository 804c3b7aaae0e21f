#!/usr/bin/env bash
# doc/architecture.md matches the code: every function it names (a word
# followed by "()") is defined or declared somewhere in source/ or include/,
# every type it names in backquotes is named in the code, and every file or folder path
# it names (source/..., include/..., a/b.h) is there.
# usage: architecture_doc.sh SOURCE_DIR
set -euo pipefail
root="$1"
doc="$root/doc/architecture.md"
code=("$root/source" "$root/include")
status=0
missing() { echo "doc/architecture.md names $1, which is not in the code"; status=1; }

# Functions: name() or Class::name().
for f in $(grep -o '[A-Za-z_][A-Za-z0-9_:]*()' "$doc" | sed 's/()$//' | sort -u); do
  name="${f##*::}"
  grep -rqw -- "$name" "${code[@]}" || missing "$f()"
  if [ "$f" != "$name" ]; then
    class="${f%%::*}"
    grep -rqE "(class|struct) $class\b" "${code[@]}" || missing "class $class"
  fi
done
# Classes and types in backquotes: `Name` starting with a capital letter.
# Types in backquotes, hyfrac's or a library's (deal.II's, CGAL's): the
# code must name them.
for c in $(grep -o '`[A-Z][A-Za-z0-9_]*`' "$doc" | tr -d '`' | sort -u); do
  grep -rqw -- "$c" "${code[@]}" || missing "type $c"
done
# Paths: source/..., include/..., and headers named as area/name.h.
for p in $(grep -oE '(source|include)/[A-Za-z0-9_/.]+' "$doc" | sed 's/[.,]$//' | sort -u); do
  [ -e "$root/$p" ] || missing "the path $p"
done
for h in $(grep -oE '\b[a-z_]+/[a-z_]+\.(h|cc)\b' "$doc" | sort -u); do
  [ -e "$root/include/hyfrac/$h" ] || [ -e "$root/source/$h" ] || [ -e "$root/$h" ] \
    || missing "the file $h"
done
[ $status -eq 0 ] && echo "doc/architecture.md: every name it cites exists"
exit $status
