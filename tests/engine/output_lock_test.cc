#include "engine/results/output_lock.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>

#include "engine/core/check.h"

namespace im3hrl::engine {
namespace {

class OutputLockTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/im3hrl_lock_XXXXXX";
    dir_ = mkdtemp(pattern);
    path_ = dir_ + "/run.h5";
  }
  void TearDown() override { std::system(("rm -rf " + dir_).c_str()); }
  std::string dir_, path_;
};

TEST_F(OutputLockTest, ASecondHolderIsRefusedWhileTheFirstHoldsIt) {
  std::optional<OutputLock> first;
  first.emplace(path_, "im3hrl run");
  EXPECT_TRUE(std::filesystem::exists(path_ + ".lock"));
  try {
    OutputLock second(path_, "im3hrl run");
    FAIL() << "a second lock on the same file was granted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another im3hrl run is writing this file"),
              std::string::npos)
        << e.what();
  }
  first.reset();
  EXPECT_FALSE(std::filesystem::exists(path_ + ".lock"));  // released and removed
  OutputLock third(path_, "im3hrl run");                   // free again
  EXPECT_TRUE(std::filesystem::exists(path_ + ".lock"));
}

// A stale lock file (a killed process leaves its .lock behind, unlocked) does not block.
TEST_F(OutputLockTest, AnUnlockedLeftoverLockFileIsTakenOver) {
  std::ofstream(path_ + ".lock") << "";
  { OutputLock lock(path_); }
  EXPECT_FALSE(std::filesystem::exists(path_ + ".lock"));
}

TEST_F(OutputLockTest, AnImpossibleLockPathGivesTheOsReason) {
  try {
    OutputLock lock(dir_ + "/missing_folder/run.h5");
    FAIL() << "a lock in a missing folder was granted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace im3hrl::engine
