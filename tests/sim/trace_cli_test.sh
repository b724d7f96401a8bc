#!/bin/sh
# `im3hrl trace`: a good replay prints a header and one CSV row per env step (plus the reset
# row); bad input (missing file, malformed row, wrong column count, bad --cubes) exits 2 and
# names the problem.
set -u
bin="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

printf 'dx,dy,dz,gripper\n1,0,0,0\n1,0,0,0\n0,0,-1,1\n' > "$dir/ok.csv"
out=$("$bin" trace --actions "$dir/ok.csv" --cubes 1.25,0.62,1.45,0.88) || fail "good trace"
[ "$(printf '%s\n' "$out" | wc -l)" -eq 5 ] || fail "expected a header and 4 rows: $out"
printf '%s\n' "$out" | head -1 | grep -q '^step,time_s,grip_x,grip_y,grip_z,finger_opening,cube0_x' ||
  fail "header"

expect2() {  # expect2 MESSAGE-PATTERN ARGS...
  pattern="$1"
  shift
  err=$("$bin" "$@" 2>&1 >/dev/null)
  rc=$?
  [ "$rc" -eq 2 ] || fail "exit $rc, not 2, for: $*"
  printf '%s' "$err" | grep -q -- "$pattern" || fail "no '$pattern' in: $err"
}
expect2 'cannot open' trace --actions "$dir/missing.csv"
printf '1,0,0,0\n1,0,x,0\n' > "$dir/malformed.csv"
expect2 'malformed.csv:2: column 3' trace --actions "$dir/malformed.csv"
printf '1,0,0,0\n\n1,0,0\n' > "$dir/short.csv"
expect2 'short.csv:3: expected 4' trace --actions "$dir/short.csv"
expect2 'needs 4 numbers' trace --actions "$dir/ok.csv" --cubes 1.25,0.62
expect2 'not on the table' trace --actions "$dir/ok.csv" --cubes 0.5,0.62,1.45,0.88
echo "PASS"
