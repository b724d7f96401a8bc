// fuzz/spec_fuzzer.cc — libFuzzer entry point: the spec parser on arbitrary text plus --set
// overrides (fuzz/fuzz_inputs.h).
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  im3hrl::fuzz::SpecInput(data, size);
  return 0;
}
