#!/bin/sh
# cmake/GenerateBuildInfo.cmake on a scratch git repository: a clean tree is "clean", two
# different uncommitted edits give two different "dirty-<hash>" states (so checkpoints and merges,
# which compare build fingerprints, cannot mistake one edit's build for another's), and the same
# edit gives the same state. Outside git (a source archive), the state names the sources by their
# content: the same tree in two places gives one "source-<hash>", an edited file another, a touched
# one (same content) the same. Usage: build_info_test.sh CMAKE SOURCE_DIR
set -eu
cmake_bin="$1"
script="$2/cmake/GenerateBuildInfo.cmake"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
state() {
  "$cmake_bin" -DSOURCE_DIR="$dir/${1:-repo}" -DOUTPUT="$dir/out.cc" -P "$script"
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

# No .git above these: mktemp's folder is outside any checkout.
for tree in archive copy; do
  mkdir -p "$dir/$tree/engine" "$dir/$tree/sim"
  printf 'int a;\n' > "$dir/$tree/engine/a.cc"
  printf 'int b;\n' > "$dir/$tree/sim/b.cc"
  printf 'project(x)\n' > "$dir/$tree/CMakeLists.txt"
done
s1=$(state archive)
s2=$(state copy)
case "$s1" in source-????????????) ;; *) fail "outside git the state is \"$s1\", not source-<12 hex>" ;; esac
[ "$s1" = "$s2" ] || fail "one tree in two places gives $s1 and $s2"
touch "$dir/copy/sim/b.cc"
[ "$(state copy)" = "$s1" ] || fail "touching a file changes the state"
printf 'int c;\n' > "$dir/copy/sim/b.cc"
s3=$(state copy)
[ "$s3" != "$s1" ] || fail "an edited source gives the same state $s1"
echo "PASS: clean, $a, $b; outside git $s1, edited $s3"
