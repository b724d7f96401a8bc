// fuzz/result_reader_fuzzer.cc — the result-file reader of `inspect`, `evaluate` and --reuse on
// byte-level mutations of small valid result files (the seed corpus), written to a temporary
// file because HDF5 reads files. Every input must give results or an InputError.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "engine/check.h"
#include "engine/final_evaluation.h"
#include "engine/result_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/im3hrl_result_fuzz_" + std::to_string(getpid()) + ".h5";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    const im3hrl::engine::RunResults run = im3hrl::engine::ReadResults(path);
    // What `evaluate` computes from what was read.
    for (const im3hrl::engine::TrialResults& t : run.trials) {
      (void)im3hrl::engine::FinalEvaluation(t);
    }
    (void)im3hrl::engine::FinalEvaluationAcrossSeeds(run);
  } catch (const im3hrl::engine::InputError&) {
  }
  std::remove(path.c_str());
  return 0;
}
