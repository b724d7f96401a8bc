// fuzz/action_csv_fuzzer.cc — the action-CSV reader of `trace` and `render` on arbitrary bytes.
// Every input must give actions or an InputError.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "engine/check.h"
#include "sim/tools/action_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    (void)im3hrl::sim::tools::ParseActionsCsv(in, "fuzz.csv");
  } catch (const im3hrl::engine::InputError&) {
  }
  return 0;
}
