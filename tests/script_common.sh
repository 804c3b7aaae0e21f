# What the script tests share (sourced): a scratch directory that is the
# working directory and is removed at the end, with every process started
# from it killed; fail MESSAGE prints "FAILED: MESSAGE" and exits 1.
work="$(mktemp -d)"
trap 'pkill -9 -f "$work/" 2>/dev/null; rm -rf "$work"' EXIT
cd "$work"
fail() { echo "FAILED: $*"; exit 1; }
# The number of the statistics column named $2 in run directory $1
# (statistics.txt's header lines "# N: name").
statistics_column() {
  awk -v name="$2" -F': ' '/^# [0-9]+: / { sub(/^# /, "", $1);
    if ($2 == name) { print $1; exit } }' "$1/statistics.txt"
}
