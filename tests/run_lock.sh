#!/usr/bin/env bash
# One run per output directory (issue 40): while a run of
# prm/granite_drop.prm writes into a directory, a second run into it (on
# one rank, or as given: mpirun -np 2) ends at once with one line naming
# the directory and the holder, exit status 1, and leaves the first run's
# files alone (the first run goes on to its end, exit 0). Once the first has
# ended, a new run takes the directory.
# usage: run_lock.sh HYFRAC SCENE [MPIRUN_PREFIX...]
set -u
hyfrac="$1"
scene="$2"
shift 2
launcher=("$@")
source "$(dirname "$0")/script_common.sh"

sed -e "s#set Directory = .*#set Directory = $work/out#" \
    -e "s#set End time = .*#set End time = 2e-3#" "$scene" > first.prm
cp first.prm second.prm
DEAL_II_NUM_THREADS=1 "$hyfrac" "$work/first.prm" > first.log 2>&1 &
first=$!
for i in $(seq 1 500); do
  [ -s out/statistics.txt ] && break
  sleep 0.02
done
[ -s out/statistics.txt ] || fail "the first run wrote no statistics"
kill -0 $first 2> /dev/null || fail "the first run ended too soon to test"

start=$(date +%s)
"${launcher[@]}" "$hyfrac" second.prm > second.out 2> second.err
status=$?
[ "$status" -ne 0 ] || fail "the second run exited 0"
[ ${#launcher[@]} -gt 0 ] || [ "$status" -eq 1 ] \
  || fail "the second run: exit status $status"
[ "$(grep -c 'hyfrac: error' second.err)" -eq 1 ] \
  || fail "the second run: $(cat second.err)"
grep -q "hyfrac: error: $work/out: another hyfrac run is writing there (host and process .* $first); wait for it to end or set another Output/Directory" \
  second.err || fail "the second run's message: $(cat second.err)"
[ $(( $(date +%s) - start )) -lt 20 ] || fail "the second run took too long"
echo "second run: $(cat second.err)"

wait $first || fail "the first run failed: $(tail -2 first.log)"
frames=$(grep -c 'part="0"' out/solution.pvd)
[ "$frames" -eq 41 ] || fail "the first run's series has $frames frames, not 41"
"${launcher[@]}" "$hyfrac" second.prm > third.log 2>&1 \
  || fail "a run after the first ended: $(tail -2 third.log)"
echo "first run: $frames frames; a run after it took the directory"
echo OK
