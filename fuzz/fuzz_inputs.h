// fuzz/fuzz_inputs.h — one input of each fuzz target, shared by the libFuzzer programs and by
// the regression test that replays the seed corpus and every past finding
// (tests/experiments/fuzz_inputs_test.cc). Each returns true if the input was accepted and
// false if it was refused with an InputError; anything else (another exception, a crash,
// undefined behaviour) is a finding.
#pragma once

#include <cstddef>
#include <cstdint>

namespace im3hrl::fuzz {

// TOML text, optionally followed by a line "%%" and one --set argument per line, parsed with
// the engine tests' fake env and agent plus the point-mass env.
bool SpecInput(const uint8_t* data, size_t size);
// The action-CSV reader of `trace` and `render`.
bool ActionCsvInput(const uint8_t* data, size_t size);
// The result-file reader (`inspect`, `evaluate`, --reuse) on the bytes of a file, written to a
// temporary path because HDF5 reads files; then what `evaluate` computes from it. `isolated`
// reads as the CLI does (ReadResultsIsolated), for replaying inputs that crash HDF5 itself.
bool ResultFileInput(const uint8_t* data, size_t size, bool isolated = false);

}  // namespace im3hrl::fuzz
