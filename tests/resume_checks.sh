#!/usr/bin/env bash
# Resume only into the same run (issue 40), on prm/granite_drop.prm with
# checkpoints every 1e-4 s:
#  1. a body moved (Translation) before resuming: refused, naming the entry;
#     an output setting changed (Frame interval): resumed;
#  2. a run from the start after an earlier one moves the earlier run's
#     files to earlier-runs/1/ and says so; resuming then continues the
#     newer run (the earlier one's higher-numbered checkpoints are not in
#     the way);
#  3. auto on another number of ranks: refused, naming the numbers;
#  4. the run's identity: a fresh run draws a new one (the earlier
#     run-identity moved aside with its files) and a resume keeps it; a
#     checkpoint of another run of the same scene copied in, or the
#     directory's run-identity removed: refused, naming both runs.
# usage: resume_checks.sh HYFRAC SCENE MPIRUN
set -u
hyfrac="$1"
scene="$2"
mpirun="$3"
source "$(dirname "$0")/script_common.sh"
one_error() {
  [ "$(grep -c 'hyfrac: error' "$1")" -eq 1 ] || fail "$1: $(cat "$1")"
}

sed -e "s#set Directory = .*#set Directory = $work/out#" \
    -e "s#set End time = .*#set End time = 6e-4#" "$scene" > scene.prm
printf 'subsection Checkpoints\n  set Interval = 1e-4\n  set Resume computation = auto\nend\n' >> scene.prm
hyfrac_run() { DEAL_II_NUM_THREADS=1 "$hyfrac" "$@"; }

# 1. Another scene; a changeable entry.
hyfrac_run scene.prm > first.log 2>&1 || fail "first run: $(tail -2 first.log)"
sed -e "s/set End time = .*/set End time = 8e-4/" \
    -e "s/set Translation = 0, 0, 0.0788/set Translation = 0, 0, 1.0788/" \
    scene.prm > moved.prm
hyfrac_run moved.prm > moved.log 2>&1
[ $? -eq 1 ] || fail "moved body: not refused"
one_error moved.log
grep -q "written for another scene: Bodies/block/Translation = 0, 0, 0.0788 there, Bodies/block/Translation = 0, 0, 1.0788 here" \
  moved.log || fail "moved body: $(cat moved.log)"
echo "moved body: $(grep 'hyfrac: error' moved.log)"
sed -e "s/set End time = .*/set End time = 8e-4/" \
    -e "s/set Frame interval = .*/set Frame interval = 1e-4/" \
    scene.prm > longer.prm
hyfrac_run longer.prm > longer.log 2>&1 || fail "longer: $(tail -2 longer.log)"
grep -q "resumed from .*/step-" longer.log || fail "longer: not resumed"
echo "other frame interval and end time: $(grep 'resumed from' longer.log)"

# 2. From the start after an earlier run; then resumed.
sed -e "s/set Resume computation = auto/set Resume computation = false/" \
    -e "s/set End time = .*/set End time = 3e-4/" scene.prm > fresh.prm
hyfrac_run fresh.prm > fresh.log 2>&1 || fail "fresh: $(tail -2 fresh.log)"
grep -q "hyfrac: $work/out held an earlier run's files: moved to $work/out/earlier-runs/1/" \
  fresh.log || fail "fresh: the earlier run was not moved aside: $(head -3 fresh.log)"
[ -s out/earlier-runs/1/statistics.txt ] && [ -d out/earlier-runs/1/checkpoints ] \
  || fail "fresh: the earlier run's files are not in earlier-runs/1"
[ "$(ls out/checkpoints | wc -l)" -le 2 ] || fail "fresh: $(ls out/checkpoints)"
newest=$(ls -d out/checkpoints/step-* | sort | tail -1)
sed -e "s/set End time = .*/set End time = 4e-4/" scene.prm > again.prm
hyfrac_run again.prm > again.log 2>&1 || fail "again: $(tail -2 again.log)"
grep -q "resumed from $work/$newest " again.log \
  || fail "again: not resumed from the newer run's $newest: $(grep resumed again.log)"
echo "from the start: $(grep 'earlier run' fresh.log); then $(grep 'resumed from' again.log)"

# 3. Another number of ranks.
sed -e "s/set End time = .*/set End time = 5e-4/" scene.prm > ranks.prm
"$mpirun" -np 2 "$hyfrac" ranks.prm > ranks.log 2>&1
[ $? -ne 0 ] || fail "2 ranks: not refused"
grep -q "written by 1 ranks, this run has 2" ranks.log \
  || fail "2 ranks: $(cat ranks.log)"
grep -q "were written by another number of MPI ranks" ranks.log \
  || fail "2 ranks: $(cat ranks.log)"
echo "2 ranks: $(grep 'hyfrac: error' ranks.log)"

# 4. The run's identity.
[ -s out/run-identity ] && [ -s out/earlier-runs/1/run-identity ] \
  || fail "identity: $(ls out out/earlier-runs/1)"
! cmp -s out/run-identity out/earlier-runs/1/run-identity \
  || fail "identity: the fresh run kept the earlier run's identity"
ours=$(cat out/run-identity)
sed -e "s#set Directory = .*#set Directory = $work/other#" fresh.prm > other.prm
hyfrac_run other.prm > other.log 2>&1 || fail "other: $(tail -2 other.log)"
theirs=$(cat other/run-identity)
rm -r out/checkpoints && cp -r other/checkpoints out/
sed -e "s/set End time = .*/set End time = 5e-4/" scene.prm > copied.prm
hyfrac_run copied.prm > copied.log 2>&1
[ $? -eq 1 ] || fail "copied checkpoint: not refused"
one_error copied.log
grep -q "of run $theirs, but $work/out/run-identity says its files are of run $ours (a checkpoint of another run?)" \
  copied.log || fail "copied checkpoint: $(cat copied.log)"
echo "copied checkpoint: $(grep 'hyfrac: error' copied.log)"
cp other/run-identity out/run-identity
hyfrac_run copied.prm > adopted.log 2>&1 || fail "adopted: $(tail -2 adopted.log)"
[ "$(cat out/run-identity)" = "$theirs" ] || fail "adopted: identity changed"
rm out/run-identity
hyfrac_run copied.prm > missing.log 2>&1
[ $? -eq 1 ] || fail "identity missing: not refused"
grep -q "out/run-identity is missing" missing.log \
  || fail "identity missing: $(cat missing.log)"
echo "identity missing: $(grep 'hyfrac: error' missing.log)"
echo OK
