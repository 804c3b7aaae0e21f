#!/usr/bin/env bash
# Checks that doc/parameters.md lists exactly what `hyfrac --print-parameters`
# prints (regenerate it with contrib/utilities/parameters-doc).
set -euo pipefail
hyfrac="$1"
doc="$2"
if diff <("$hyfrac" --print-parameters) \
        <(sed -n '/^```$/,/^```$/p' "$doc" | sed '1d;$d') > /dev/null; then
  echo "OK: $doc is current"
else
  echo "FAILED: $doc differs from hyfrac --print-parameters;" \
       "run contrib/utilities/parameters-doc"
  exit 1
fi
