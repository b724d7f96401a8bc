#!/usr/bin/env bash
# scripts/fuzz.sh TARGET SECONDS [LIBFUZZER FLAGS...] — build one libFuzzer target (clang, ASan
# + UBSan) in build-fuzz/ and run it for SECONDS from the seed corpus in fuzz/corpus/<name>/.
# result_reader runs in libFuzzer's fork mode and goes on after a crash: libhdf5 itself (not
# instrumented, not ours) crashes on some corrupt files, which the CLI contains in a child
# process (engine/results/result_reader.h); each crash is kept in findings/ for triage.
# TARGET: spec, action_csv or result_reader. The working corpus grows in build-fuzz/corpus/;
# crashes land in build-fuzz/findings/. Prints libFuzzer's final stats (execs, coverage).
set -euo pipefail
cd "$(dirname "$0")/.."
target="${1:?usage: scripts/fuzz.sh spec|action_csv|result_reader SECONDS}"
seconds="${2:?usage: scripts/fuzz.sh TARGET SECONDS}"
shift 2
extra=("$@")
[ "$target" = result_reader ] && extra=(-fork=1 -ignore_crashes=1 -ignore_ooms=1 "${extra[@]}")
case "$target" in spec | action_csv | result_reader) ;; *)
  echo "scripts/fuzz.sh: unknown target \"$target\" (spec, action_csv, result_reader)" >&2
  exit 2
  ;;
esac
case "$seconds" in '' | *[!0-9]*)
  echo "scripts/fuzz.sh: SECONDS must be a whole number, got \"$seconds\"" >&2
  exit 2
  ;;
esac

scripts/install-deps.sh
if ! command -v clang++ > /dev/null; then
  [ "$(id -u)" -eq 0 ] || { echo "scripts/fuzz.sh: clang is missing; run as root to install it" >&2; exit 1; }
  apt-get install -y --no-install-recommends clang
fi

build=build-fuzz
mkdir -p "$build"
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
sanitize="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIM3HRL_FUZZ=ON -DBUILD_TESTING=OFF \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" \
  "-DCMAKE_CXX_FLAGS=$sanitize -fsanitize=fuzzer-no-link" \
  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" > "$build/configure.log"
cmake --build "$build" -j "$(nproc)" --target "${target}_fuzzer"

corpus="$build/corpus/$target"
findings="$build/findings/$target"
mkdir -p "$corpus" "$findings"
# halt_on_error: the first report is the finding. HDF5 keeps some global state for the life
# of the process, which LeakSanitizer would count once per process, not per input.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp"
set +e
"$build/fuzz/${target}_fuzzer" "$corpus" "fuzz/corpus/$target" -max_total_time="$seconds" \
  -rss_limit_mb=2048 -timeout=20 -artifact_prefix="$findings/" -print_final_stats=1 \
  "${extra[@]}" 2>&1 |
  tee "$build/$target.log" | grep -E '^(#[0-9]+[[:space:]]+(INITED|DONE)|stat::|==[0-9]+==|SUMMARY|artifact_prefix|Test unit written|INFO: fuzzed for)' || true
status=${PIPESTATUS[0]}
set -e
echo "fuzz $target: exit $status; log $build/$target.log; corpus $(ls "$corpus" | wc -l) inputs"
exit "$status"
