// fuzz/result_reader_fuzzer.cc — libFuzzer entry point: the result-file reader on byte-level
// mutations of small valid result files (fuzz/fuzz_inputs.h).
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  im3hrl::fuzz::ResultFileInput(data, size);
  return 0;
}
