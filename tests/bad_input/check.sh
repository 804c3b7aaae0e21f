#!/usr/bin/env bash
# Runs hyfrac on one malformed input and checks that it fails cleanly: a
# non-zero exit, exactly one line on stderr starting with "hyfrac: error:",
# containing the text given on the input's first line ("# expect: ...").
set -u
hyfrac="$1"
input="$2"
expect="$(head -n 1 "$input" | sed 's/^# expect: //')"
work="$(mktemp -d)"
cd "$work"
"$hyfrac" "$input" > stdout 2> stderr
status=$?
lines=$(wc -l < stderr)
message="$(cat stderr)"
rm -rf "$work"
echo "exit status $status; message: $message"
[ "$status" -ne 0 ] || { echo "FAILED: exit status 0"; exit 1; }
[ "$lines" -eq 1 ] || { echo "FAILED: $lines lines on stderr, expected 1"; exit 1; }
case "$message" in
  "hyfrac: error: "*) ;;
  *) echo "FAILED: message does not start with 'hyfrac: error: '"; exit 1 ;;
esac
case "$message" in
  *"$expect"*) echo "OK" ;;
  *) echo "FAILED: expected the message to contain: $expect"; exit 1 ;;
esac
