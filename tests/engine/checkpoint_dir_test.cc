#include "engine/run/checkpoint_dir.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "engine/core/check.h"

namespace im3hrl::engine {
namespace {

namespace fs = std::filesystem;

class CheckpointDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/im3hrl_ckptdir_XXXXXX";
    dir_ = mkdtemp(pattern);
    out_ = dir_ + "/run.h5";
  }
  void TearDown() override { std::system(("rm -rf " + dir_).c_str()); }
  std::string dir_, out_;
};

TEST_F(CheckpointDirTest, AbsentOrEmptyIsUsableAndGetsTheMarker) {
  EXPECT_EQ(CheckpointDirRefusal(out_), "");
  fs::create_directories(CheckpointDir(out_));
  EXPECT_EQ(CheckpointDirRefusal(out_), "");
  PrepareCheckpointDir(out_);
  EXPECT_TRUE(fs::exists(CheckpointDir(out_) + "/" + kCheckpointMarker));
  std::ofstream(CheckpointDir(out_) + "/anything") << "x";
  EXPECT_EQ(CheckpointDirRefusal(out_), "");  // marked: the engine's own
}

TEST_F(CheckpointDirTest, AFolderOrFileOfSomeoneElsesIsRefused) {
  fs::create_directories(CheckpointDir(out_));
  std::ofstream(CheckpointDir(out_) + "/notes.txt") << "mine";
  EXPECT_NE(CheckpointDirRefusal(out_).find("not made by im3hrl"), std::string::npos);
  EXPECT_THROW(PrepareCheckpointDir(out_), InputError);
  fs::remove_all(CheckpointDir(out_));
  std::ofstream(CheckpointDir(out_)) << "a file";
  EXPECT_NE(CheckpointDirRefusal(out_).find("is not a folder"), std::string::npos);
}

TEST_F(CheckpointDirTest, RemovalTakesOnlyWhatTheEngineWrote) {
  PrepareCheckpointDir(out_);
  const std::string d = CheckpointDir(out_);
  fs::create_directories(d + "/trial_0.store");
  std::ofstream(d + "/trial_0.h5") << "x";
  std::ofstream(d + "/trial_12.h5.tmp") << "x";
  std::ofstream(d + "/trial_0.store/agent.replay.store.block_0.g3.h5") << "x";
  EXPECT_EQ(RemoveCheckpointDir(out_), "");
  EXPECT_FALSE(fs::exists(d));

  PrepareCheckpointDir(out_);
  std::ofstream(d + "/trial_0.h5") << "x";
  std::ofstream(d + "/notes.txt") << "mine";
  fs::create_directories(d + "/trial_1.store");
  std::ofstream(d + "/trial_1.store/README") << "mine too";
  EXPECT_EQ(RemoveCheckpointDir(out_), d);
  EXPECT_FALSE(fs::exists(d + "/trial_0.h5"));
  EXPECT_TRUE(fs::exists(d + "/notes.txt"));
  EXPECT_TRUE(fs::exists(d + "/trial_1.store/README"));
}

TEST_F(CheckpointDirTest, PreparingRemovesAKilledSavesTemporaryFiles) {
  PrepareCheckpointDir(out_);
  std::ofstream(CheckpointDir(out_) + "/trial_3.h5.tmp") << "half";
  std::ofstream(CheckpointDir(out_) + "/trial_3.h5") << "whole";
  PrepareCheckpointDir(out_);
  EXPECT_FALSE(fs::exists(CheckpointDir(out_) + "/trial_3.h5.tmp"));
  EXPECT_TRUE(fs::exists(CheckpointDir(out_) + "/trial_3.h5"));
}

}  // namespace
}  // namespace im3hrl::engine
