// Replays the fuzzers' seed corpus (fuzz/corpus/) and every input a fuzzer once found
// (tests/fuzz_regressions/, named after what it found) through the same entry points the
// fuzzers use: each must be accepted or refused with an InputError, never crash or throw
// anything else. Under scripts/test-sanitizers.sh this also re-checks them for memory errors.
#include "fuzz/fuzz_inputs.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace im3hrl {
namespace {

namespace fs = std::filesystem;
using Entry = bool (*)(const uint8_t*, size_t);

// Findings named hdf5_* are bugs inside libhdf5 itself (not instrumented, not ours to fix). The
// CLI contains them in a forked child, but under AddressSanitizer that child's report is itself
// a finding: scripts/test-sanitizers.sh would never be clean. Replayed in normal builds only.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif

bool SkippedHere(const fs::path& path) {
  return kAddressSanitizer && path.filename().string().rfind("hdf5_", 0) == 0;
}

std::vector<char> Bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

bool Accepts(Entry entry, const fs::path& path) {
  const std::vector<char> bytes = Bytes(path);
  return entry(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

// Every file of the target's corpus and regressions; returns how many there were.
int ReplayAll(const std::string& target, Entry entry) {
  int count = 0;
  for (const char* root : {"/fuzz/corpus/", "/tests/fuzz_regressions/"}) {
    const fs::path dir = std::string(IM3HRL_SOURCE_DIR) + root + target;
    if (!fs::exists(dir)) continue;
    for (const fs::directory_entry& file : fs::directory_iterator(dir)) {
      if (SkippedHere(file.path())) continue;
      EXPECT_NO_THROW(Accepts(entry, file.path())) << file.path();
      ++count;
    }
  }
  return count;
}

const std::string kCorpus = std::string(IM3HRL_SOURCE_DIR) + "/fuzz/corpus/";

TEST(FuzzInputsTest, SpecCorpusAndFindingsEndInASpecOrAnInputError) {
  EXPECT_GE(ReplayAll("spec", fuzz::SpecInput), 2);
  EXPECT_TRUE(Accepts(fuzz::SpecInput, kCorpus + "spec/fake.toml"));
  const std::string bad = "[experiment]\nname = \"x\"\nseeds = [nan]\n";
  EXPECT_FALSE(fuzz::SpecInput(reinterpret_cast<const uint8_t*>(bad.data()), bad.size()));
}

TEST(FuzzInputsTest, ActionCsvCorpusAndFindingsEndInActionsOrAnInputError) {
  EXPECT_GE(ReplayAll("action_csv", fuzz::ActionCsvInput), 3);
  EXPECT_TRUE(Accepts(fuzz::ActionCsvInput, kCorpus + "action_csv/ok.csv"));
  EXPECT_FALSE(Accepts(fuzz::ActionCsvInput, kCorpus + "action_csv/malformed.csv"));
}

// Read as the CLI reads them: some findings crash HDF5 itself, which only the isolated read
// turns into an InputError.
bool IsolatedResultFile(const uint8_t* data, size_t size) {
  return fuzz::ResultFileInput(data, size, /*isolated=*/true);
}

TEST(FuzzInputsTest, ResultFileCorpusAndFindingsEndInResultsOrAnInputError) {
  EXPECT_GE(ReplayAll("result_reader", IsolatedResultFile), kAddressSanitizer ? 2 : 7);
  EXPECT_TRUE(Accepts(IsolatedResultFile, kCorpus + "result_reader/complete.h5"));
  EXPECT_TRUE(Accepts(IsolatedResultFile, kCorpus + "result_reader/killed.h5.part"));
  if (kAddressSanitizer) GTEST_SKIP() << "the HDF5 crash input is replayed in normal builds";
  EXPECT_FALSE(Accepts(IsolatedResultFile, std::string(IM3HRL_SOURCE_DIR) +
                                               "/tests/fuzz_regressions/result_reader/"
                                               "hdf5_h5hg_read_heap_overflow.h5"));
}

}  // namespace
}  // namespace im3hrl
