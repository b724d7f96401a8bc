// fuzz/action_csv_fuzzer.cc — libFuzzer entry point: the action-CSV reader on arbitrary bytes
// (fuzz/fuzz_inputs.h).
#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  im3hrl::fuzz::ActionCsvInput(data, size);
  return 0;
}
