#!/usr/bin/env bash
# scripts/test-sanitizers.sh — the whole test suite built with AddressSanitizer and
# UndefinedBehaviorSanitizer (GCC, build-sanitize/), LeakSanitizer on at every process exit.
# Every report, from a test binary or from an im3hrl process a test starts, is written to
# build-sanitize/reports/; the run is clean only if ctest passes and that folder stays empty.
# Left out (IM3HRL_SANITIZE): the four *_allocation_test binaries, which replace malloc or
# operator new to count allocations and crash under ASan's allocator; what they pin does not
# depend on it. Built without MPI (IM3HRL_WITH_MPI=OFF): Open MPI keeps allocations past exit that
# LeakSanitizer would report; the MPI tests run in the plain suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh

build=build-sanitize
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
sanitize="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
start=$(date +%s)
# Build type "Sanitize" has no flags of its own: -O1 compiles Eigen-heavy code several times
# faster than -O3 with ASan and gives the same bits (-ffp-contract=off, the same ISA level as a
# Release build, which a first configure resolves), so the golden hashes still hold.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Sanitize -DIM3HRL_WITH_MPI=OFF "${launcher[@]}" > /dev/null
isa=$(sed -n 's/^IM3HRL_ISA:STRING=//p' "$build/CMakeCache.txt")
flags="$sanitize -O1 -g -DNDEBUG -march=$isa -ffp-contract=off"
cmake -S . -B "$build" -DIM3HRL_SANITIZE=ON "-DCMAKE_C_FLAGS=$flags" "-DCMAKE_CXX_FLAGS=$flags" \
  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" > /dev/null
cmake --build "$build" -j "$(nproc)"
built=$(date +%s)

reports="$PWD/$build/reports"
rm -rf "$reports"
mkdir -p "$reports"
# detect_leaks: the LeakSanitizer pass, at the exit of every sanitized process.
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:log_path=$reports/asan"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$reports/ubsan"
# print_suppressions=0: a process whose only leaks are suppressed writes no report.
export LSAN_OPTIONS="log_path=$reports/lsan:suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0"
status=0
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 1800 || status=$?
done_at=$(date +%s)

if [ -n "$(ls -A "$reports")" ]; then
  echo "sanitizer reports in $reports:"
  head -n 40 "$reports"/*
  status=1
fi
echo "test-sanitizers: build $((built - start)) s, tests $((done_at - built)) s, exit $status"
exit "$status"
