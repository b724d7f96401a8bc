#include "engine/results/result_writer.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "engine/core/check.h"
#include "engine/results/result_reader.h"

namespace im3hrl::engine {
namespace {

bool Exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

class ResultWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/im3hrl_writer_XXXXXX";
    dir_ = mkdtemp(pattern);
    path_ = dir_ + "/run.h5";
  }
  void TearDown() override { std::system(("rm -rf " + dir_).c_str()); }

  std::vector<TrialLayout> Layouts() const {
    TrialLayout a;
    a.method = "A";
    a.algorithm = "random";
    a.env_type = "point_mass";
    a.seed = 3;
    a.modules = {{"reach", 2, 0, 2, true}, {"distractor1", 2, 2, 2, false}};
    a.train_metrics = {"critic_loss", "actor_loss"};
    TrialLayout b = a;
    b.seed = 10;
    return {a, b};
  }

  Provenance MakeProvenance() const {
    Provenance p;
    p.spec = "[experiment]\nname = \"run\"\n";
    p.spec_path = "run.toml";
    return p;
  }

  std::string dir_, path_;
};

TEST_F(ResultWriterTest, CompleteRunIsRenamedAndReadsBack) {
  {
    ResultWriter writer(path_, MakeProvenance(), Layouts());
    EXPECT_TRUE(Exists(path_ + ".part"));
    EXPECT_FALSE(Exists(path_));
    for (int trial = 0; trial < 2; ++trial) {
      for (int epoch = -1; epoch < 3; ++epoch) {
        EvaluationRow row;
        row.epoch = epoch;
        row.episode = (epoch + 1) * 100;
        row.success = {0.25f * (epoch + 1), 0.0f};
        row.episodes = {4, 4};
        row.success_achievable = row.success[0];
        writer.AppendEvaluation(trial, row);
      }
      writer.AppendCurriculum(trial, 100, {{0.1f, 0.0f}, {0.05f, 0.0f}, {0.7f, 0.3f}});
      writer.AppendTrain(trial, 100, {1.5f, -2.0f});
    }
    writer.Finish({{Status::kComplete, "", 1.0}, {Status::kComplete, "", 2.0}}, true, "");
  }
  EXPECT_TRUE(Exists(path_));
  EXPECT_FALSE(Exists(path_ + ".part"));
  const RunResults run = ReadResults(path_);
  EXPECT_EQ(run.status, engine::Status::kComplete);
  EXPECT_FALSE(run.opened_while_incomplete);
  EXPECT_FALSE(run.finished.empty());
  ASSERT_EQ(run.trials.size(), 2u);
  EXPECT_EQ(run.trials[0].seed, 3);
  EXPECT_EQ(run.trials[1].seed, 10);  // creation order, not name order ("seed_10" < "seed_3")
  EXPECT_EQ(run.trials[0].status, engine::Status::kComplete);
  EXPECT_EQ(run.trials[1].wall_seconds, 2.0);
  ASSERT_EQ(run.trials[0].eval_episode.size(), 4u);
  EXPECT_EQ(run.trials[0].eval_episode.back(), 300);
  EXPECT_EQ(run.trials[0].eval_success[3 * 2 + 0], 0.75f);  // row 3 (epoch 2), module 0
  EXPECT_EQ(run.trials[0].modules, (std::vector<std::string>{"reach", "distractor1"}));
  EXPECT_EQ(run.trials[0].curriculum_rows, 1);
  EXPECT_EQ(run.trials[0].train_rows, 1);
}

off_t SizeOf(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0 ? st.st_size : -1;
}

// SWMR growth a row at a time leaves most of a long run's .part unreclaimed (quick.h5: ~15 KB
// of data in ~800 KB): the complete file is a fresh copy, with the same contents.
TEST_F(ResultWriterTest, CompleteFileIsACompactCopyWithTheSameContents) {
  off_t part_size = 0;
  {
    ResultWriter writer(path_, MakeProvenance(), Layouts());
    for (int row = 0; row < 2000; ++row) {
      for (int trial = 0; trial < 2; ++trial) {
        const float x = 0.001f * static_cast<float>(row + trial);
        writer.AppendCurriculum(trial, row, {{x, 0.0f}, {x, 0.0f}, {0.5f, 0.5f}});
        writer.AppendTrain(trial, row, {x, -x});
      }
      if (row % 50 == 0) writer.Flush();  // as the runner does after every rollout call
    }
    writer.Flush();
    part_size = SizeOf(path_ + ".part");
    writer.Finish({{Status::kComplete, "", 1.0}, {Status::kComplete, "", 2.0}}, true, "");
  }
  EXPECT_FALSE(Exists(path_ + ".part"));
  EXPECT_FALSE(Exists(path_ + ".compacting"));
  const off_t final_size = SizeOf(path_);
  EXPECT_LT(final_size, part_size / 2) << "part " << part_size << " B, final " << final_size;
  const RunResults run = ReadResults(path_);
  EXPECT_EQ(run.status, engine::Status::kComplete);
  EXPECT_EQ(run.spec_path, "run.toml");
  ASSERT_EQ(run.trials.size(), 2u);
  EXPECT_EQ(run.trials[1].seed, 10);  // creation order survives the copy
  EXPECT_EQ(run.trials[1].curriculum_rows, 2000);
  EXPECT_EQ(run.trials[0].train_rows, 2000);
}

TEST_F(ResultWriterTest, FailedRunStaysPartWithTheError) {
  {
    ResultWriter writer(path_, MakeProvenance(), Layouts());
    writer.Finish({{Status::kComplete, "", 1.0}, {Status::kFailed, "NaN in critic", 0.5}}, false,
                  "A/seed_10: NaN in critic");
  }
  EXPECT_FALSE(Exists(path_));
  const RunResults run = ReadResults(path_ + ".part");
  EXPECT_EQ(run.status, engine::Status::kFailed);
  EXPECT_EQ(run.error, "A/seed_10: NaN in critic");
  EXPECT_EQ(run.trials[1].status, engine::Status::kFailed);
  EXPECT_EQ(run.trials[1].error, "NaN in critic");
}

TEST_F(ResultWriterTest, AbandonedRunSaysRunning) {
  {
    ResultWriter writer(path_, MakeProvenance(), Layouts());
    EvaluationRow row;
    row.success = {0.5f, 0.0f};
    row.episodes = {2, 2};
    writer.AppendEvaluation(0, row);
    writer.Flush();
  }  // destroyed without Finish, as when an exception escapes the run
  const RunResults run = ReadResults(path_ + ".part");
  EXPECT_EQ(run.status, engine::Status::kRunning);
  EXPECT_EQ(run.trials[0].eval_episode.size(), 1u);
}

TEST_F(ResultWriterTest, AnEarlierPartFileIsMovedAsideNotOverwritten) {
  {
    std::FILE* f = std::fopen((path_ + ".part").c_str(), "w");
    std::fputs("old", f);
    std::fclose(f);
  }
  ResultWriter writer(path_, MakeProvenance(), Layouts());
  EXPECT_EQ(writer.moved_aside(), path_ + ".part.1");
  EXPECT_TRUE(Exists(path_ + ".part.1"));
  writer.Finish({{Status::kComplete, "", 0}, {Status::kComplete, "", 0}}, true, "");
}

TEST_F(ResultWriterTest, NonResultFilesAreRejected) {
  {
    std::FILE* f = std::fopen(path_.c_str(), "w");
    std::fputs("not hdf5", f);
    std::fclose(f);
  }
  EXPECT_THROW(ReadResults(path_), InputError);
  EXPECT_THROW(ReadResults(dir_ + "/missing.h5"), InputError);
}

}  // namespace
}  // namespace im3hrl::engine

namespace im3hrl::engine {
namespace {

// A status the engine never writes (a damaged or foreign file) is refused by name, not read as
// some other status.
TEST_F(ResultWriterTest, AStatusThatIsNoneOfTheThreeIsRefusedByName) {
  {
    ResultWriter writer(path_, MakeProvenance(), Layouts());
    writer.Finish({{Status::kComplete, "", 1.0}, {Status::kComplete, "", 2.0}}, true, "");
  }
  {
    h5::Hid file(H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    ASSERT_GE(file.get(), 0);
    h5::Check(H5Adelete(file.get(), "status"), "delete status");
    h5::WriteAttribute(file.get(), "status", std::string("finished"));
  }
  try {
    ReadResults(path_);
    ADD_FAILURE() << "read a file of status \"finished\"";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("status \"finished\" is none of running, complete, failed"),
        std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace im3hrl::engine
