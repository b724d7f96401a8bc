#include "engine/results/result_reuse.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include "engine/core/build_info.h"
#include "engine/results/result_writer.h"

namespace im3hrl::engine {
namespace {

RunResults Complete() {
  RunResults run;
  run.status = engine::Status::kComplete;
  run.build = "im3hrl abc (clean) ...";
  run.spec = "[experiment]\nname = \"x\"\n";
  return run;
}

TEST(IsReusable, OnlyACompleteRunOfTheSameSpecByTheSameCleanBuild) {
  const RunResults run = Complete();
  EXPECT_TRUE(IsReusable(run, run.spec, "", run.build, "clean"));
  EXPECT_FALSE(IsReusable(run, run.spec + "seeds = [1]\n", "", run.build, "clean"));
  EXPECT_FALSE(IsReusable(run, run.spec, "", "im3hrl def (clean) ...", "clean"));
  EXPECT_FALSE(IsReusable(run, run.spec, "", run.build, "dirty"));
  EXPECT_FALSE(IsReusable(run, run.spec, "", run.build, "unknown"));
  for (const Status status : {Status::kFailed, Status::kRunning}) {
    RunResults unfinished = run;
    unfinished.status = status;
    EXPECT_FALSE(IsReusable(unfinished, run.spec, "", run.build, "clean")) << StatusName(status);
  }
  // A shard stands for itself only: not for the whole run, nor for another shard.
  RunResults shard = run;
  shard.shard = "0/2";
  EXPECT_TRUE(IsReusable(shard, run.spec, "0/2", run.build, "clean"));
  EXPECT_FALSE(IsReusable(shard, run.spec, "", run.build, "clean"));
  EXPECT_FALSE(IsReusable(shard, run.spec, "1/2", run.build, "clean"));
  EXPECT_FALSE(IsReusable(run, run.spec, "0/2", run.build, "clean"));
}

class IsCurrentResultTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/im3hrl_reuse_XXXXXX";
    dir_ = mkdtemp(pattern);
  }
  void TearDown() override { std::system(("rm -rf " + dir_).c_str()); }
  std::string dir_;
};

TEST_F(IsCurrentResultTest, AFileThisBuildFinishedIsCurrentOnlyFromACleanCheckout) {
  const std::string path = dir_ + "/run.h5", spec = "[experiment]\nname = \"run\"\n";
  {
    Provenance provenance;
    provenance.spec = spec;
    ResultWriter writer(path, provenance, {});
    writer.Finish({}, true, "");
  }
  const bool clean = std::string(GetBuildInfo().git_state) == "clean";
  EXPECT_EQ(IsCurrentResult(path, spec, ""), clean);
  EXPECT_FALSE(IsCurrentResult(path, spec + "description = \"changed\"\n", ""));
}

TEST_F(IsCurrentResultTest, MissingAndForeignFilesAreNotCurrent) {
  EXPECT_FALSE(IsCurrentResult(dir_ + "/missing.h5", "", ""));
  const std::string path = dir_ + "/text.h5";
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("not hdf5", f);
  std::fclose(f);
  EXPECT_FALSE(IsCurrentResult(path, "", ""));
}

}  // namespace
}  // namespace im3hrl::engine
