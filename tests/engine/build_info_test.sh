#!/bin/sh
# cmake/GenerateBuildInfo.cmake on a scratch git repository: a clean tree is "clean", two
# different uncommitted edits give two different "dirty-<hash>" states (so checkpoints and merges,
# which compare build fingerprints, cannot mistake one edit's build for another's), and the same
# edit gives the same state. Usage: build_info_test.sh CMAKE SOURCE_DIR
set -eu
cmake_bin="$1"
script="$2/cmake/GenerateBuildInfo.cmake"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
state() {
  "$cmake_bin" -DSOURCE_DIR="$dir/repo" -DOUTPUT="$dir/out.cc" -P "$script"
  sed -n 's/.*static const BuildInfo info{"[^"]*", "\([^"]*\)".*/\1/p' "$dir/out.cc"
}
fail() { echo "FAIL: $*"; exit 1; }
git init -q "$dir/repo"
printf 'one\n' > "$dir/repo/file"
git -C "$dir/repo" add file
git -C "$dir/repo" -c user.name=t -c user.email=t@t commit -q -m first
[ "$(state)" = clean ] || fail "a clean tree gives \"$(state)\""
printf 'two\n' > "$dir/repo/file"
a=$(state)
printf 'three\n' > "$dir/repo/file"
b=$(state)
printf 'two\n' > "$dir/repo/file"
a_again=$(state)
case "$a" in dirty-????????????) ;; *) fail "an edit gives \"$a\", not dirty-<12 hex>" ;; esac
[ "$a" != "$b" ] || fail "two different edits give the same state $a"
[ "$a" = "$a_again" ] || fail "the same edit gives $a and then $a_again"
echo "PASS: clean, $a, $b"
