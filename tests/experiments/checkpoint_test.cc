// End-to-end tests of `run --checkpoint-every K` and `--resume` (engine/run/trial_checkpoint.h): a
// run SIGKILLed at several points and resumed each time ends with every /trials dataset equal to
// the uninterrupted run's, for every checkpointable agent; checkpoints of another spec are
// refused with exit 2 before anything is written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>

#include "engine/results/content_digest.h"
#include "engine/results/hdf5_util.h"
#include "engine/results/result_reader.h"
#include "engine/results/result_schema.h"
#include "engine/results/series_io.h"
#include "tests/experiments/program_test.h"

namespace im3hrl {
namespace {

using ::testing::HasSubstr;

class CheckpointTest : public ProgramTest {
 protected:
  std::string Spec() const {
    return std::string(IM3HRL_SOURCE_DIR) + "/tests/experiments/checkpoint.toml";
  }
  // Starts `im3hrl run` with checkpoints every epoch and kills it with SIGKILL once it has
  // written a new checkpoint of trial 0 (renamed into place: a new inode) and `extra` later, so
  // the kill lands wherever that is, whatever the machine's speed.
  void RunAndKill(const std::string& out, std::chrono::milliseconds extra, bool resume,
                  const std::string& extra_args = "") const {
    const std::string checkpoint = out + ".ckpt/trial_0.h5";
    const auto inode = [&]() -> ino_t {
      struct stat st;
      return stat(checkpoint.c_str(), &st) == 0 ? st.st_ino : 0;
    };
    const ino_t before = inode();
    const pid_t pid = fork();
    if (pid == 0) {
      const std::string command = std::string(IM3HRL_BINARY) + " run " + Spec() +
                                  " --quiet --threads 2 --checkpoint-every 1" +
                                  (resume ? " --resume" : "") + extra_args + " --out " + out;
      execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    ASSERT_GT(pid, 0);
    for (int i = 0; i < 6000 && (inode() == 0 || inode() == before); ++i) {
      if (waitpid(pid, nullptr, WNOHANG) == pid) return;  // finished first: nothing to kill
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(extra);
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  // Trial 0's checkpoint of a run killed just after it wrote one, opened for editing (an invalid
  // handle, and a failure, if there is none).
  engine::h5::Hid KilledRunsCheckpoint(const std::string& out) const {
    RunAndKill(out, std::chrono::milliseconds(0), false);
    const std::string checkpoint = out + ".ckpt/trial_0.h5";
    engine::h5::Hid file(H5Fopen(checkpoint.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    if (!file) ADD_FAILURE() << "no checkpoint at " << checkpoint;
    return file;
  }
};

TEST_F(CheckpointTest, KilledAndResumedRunsEqualTheUninterruptedRun) {
  const std::string want = dir_ + "/uninterrupted.h5", got = dir_ + "/resumed.h5";
  ASSERT_EQ(Run("run " + Spec() + " --quiet --threads 2 --out " + want).exit_code, 0);
  // Killed three times at different points, resumed each time, then left to finish. Where a
  // kill lands does not matter: each resume starts from the last checkpoint written whole.
  RunAndKill(got, std::chrono::milliseconds(130), false);
  RunAndKill(got, std::chrono::milliseconds(0), true);
  RunAndKill(got, std::chrono::milliseconds(70), true);
  EXPECT_TRUE(std::filesystem::exists(got + ".ckpt/trial_0.h5"));
  const ProgramResult finish =
      Run("run " + Spec() + " --quiet --threads 2 --checkpoint-every 1 --resume --out " + got);
  ASSERT_EQ(finish.exit_code, 0) << finish.output;
  const auto a = TrialDatasets(want), b = TrialDatasets(got);
  EXPECT_GT(a.size(), 20u);
  EXPECT_TRUE(a == b) << "the resumed run differs from the uninterrupted one";
  EXPECT_EQ(engine::ReadResults(got).status, engine::Status::kComplete);
  EXPECT_FALSE(std::filesystem::exists(got + ".ckpt"));  // removed with the run complete
}

TEST_F(CheckpointTest, CheckpointsOfAnotherSpecAreRefused) {
  const std::string out = dir_ + "/run.h5";
  RunAndKill(out, std::chrono::milliseconds(0), false);
  ASSERT_TRUE(std::filesystem::exists(out + ".ckpt/trial_0.h5"));
  const ProgramResult other = Run("run " + Spec() + " --quiet --checkpoint-every 1 --resume " +
                                  "--set schedule.eval_episodes=6 --out " + out);
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_THAT(other.output, HasSubstr("cannot resume from it: it was written from another "
                                      "effective spec"));
  EXPECT_FALSE(std::filesystem::exists(out));
  // Written where the networks ran on other kernels (a node of another CPU kind): refused too.
  {
    const std::string checkpoint = out + ".ckpt/trial_0.h5";
    engine::h5::Hid file(H5Fopen(checkpoint.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    ASSERT_GE(file.get(), 0);
    ASSERT_GE(H5Adelete(file.get(), "nn_backends"), 0);
    engine::h5::WriteAttribute(file.get(), "nn_backends", std::string("onednn 9.9.9, isa avx2"));
  }
  const ProgramResult elsewhere =
      Run("run " + Spec() + " --quiet --checkpoint-every 1 --resume --out " + out);
  EXPECT_EQ(elsewhere.exit_code, 2);
  EXPECT_THAT(elsewhere.output, HasSubstr("onednn 9.9.9, isa avx2"));
  EXPECT_THAT(elsewhere.output, HasSubstr("another CPU kind"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

// A checkpoint holds the trial's rows as a result file does: every series of the schema at its
// path, of its type class, rank and module count (engine/results/series_io.h); a checkpoint of
// another format version is refused with the versions named.
TEST_F(CheckpointTest, HoldsTheRowsAsTheResultSchemaSaysAndNamesAnotherVersion) {
  const std::string out = dir_ + "/run.h5";
  {
    const engine::h5::Hid file = KilledRunsCheckpoint(out);
    ASSERT_TRUE(file);
    const size_t modules =
        static_cast<size_t>(engine::h5::ReadInt64Attribute(file.get(), "modules"));
    EXPECT_EQ(modules, 3u);  // the fixture's two reach modules and a distractor
    size_t eval_rows = 0;
    for (int s = 0; s < engine::kTrialSeriesCount; ++s) {
      const auto series = static_cast<engine::TrialSeries>(s);
      const std::vector<double> values = engine::ReadSeries(file.get(), "/", series, modules);
      if (series == engine::kEvalEpisode) eval_rows = values.size();
      EXPECT_FALSE(values.empty()) << engine::SeriesPath(engine::kTrialSeries[s]);
    }
    EXPECT_GE(eval_rows, 2u);  // before training and after the first epoch
    ASSERT_GE(H5Adelete(file.get(), "version"), 0);
    engine::h5::WriteAttribute(file.get(), "version", int64_t{1});
  }
  const ProgramResult old =
      Run("run " + Spec() + " --quiet --checkpoint-every 1 --resume --out " + out);
  EXPECT_EQ(old.exit_code, 2);
  EXPECT_THAT(old.output, HasSubstr("format version 1; this build reads version 2"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

// A resumed trial's wall_seconds adds the time its earlier attempts had spent by their last
// checkpoint: here a checkpoint is made to say 10 000 s, far more than this fixture can take.
TEST_F(CheckpointTest, AResumedTrialCountsTheTimeOfItsEarlierAttempts) {
  const std::string out = dir_ + "/run.h5";
  {
    const engine::h5::Hid file = KilledRunsCheckpoint(out);
    ASSERT_TRUE(file);
    ASSERT_GE(H5Adelete(file.get(), "wall_seconds"), 0);
    engine::h5::WriteAttribute(file.get(), "wall_seconds", 10000.0);
    // Sealed again: a resume refuses a checkpoint whose contents differ from their digest.
    const uint64_t digest = engine::ContentDigest(file.get(), {"content_digest"});
    int64_t stored;
    std::memcpy(&stored, &digest, sizeof(stored));
    engine::h5::WriteAttribute(file.get(), "content_digest", stored);
  }
  const ProgramResult finish =
      Run("run " + Spec() + " --quiet --threads 2 --checkpoint-every 1 --resume --out " + out);
  ASSERT_EQ(finish.exit_code, 0) << finish.output;
  const engine::RunResults results = engine::ReadResults(out);
  ASSERT_EQ(results.trials.size(), 2u);
  EXPECT_GE(results.trials[0].wall_seconds, 10000.0);
  EXPECT_LT(results.trials[1].wall_seconds, 10000.0);
}

// The other learning agents on the same fixture: killed once just after a checkpoint, resumed,
// equal. (The random agent takes no ddpg keys, so this fixture cannot name it.)
TEST_F(CheckpointTest, EveryOtherAgentResumesBitIdentically) {
  for (const std::string algorithm : {"mg_me", "her_ddpg_flat"}) {
    const std::string set =
        " --set method.CURIOUS.algorithm=" + algorithm + " --set schedule.epochs=60";
    const std::string want = dir_ + "/" + algorithm + "_a.h5", got = dir_ + "/" + algorithm + ".h5";
    ASSERT_EQ(Run("run " + Spec() + set + " --quiet --threads 2 --out " + want).exit_code, 0);
    RunAndKill(got, std::chrono::milliseconds(20), false, set);
    const ProgramResult finish = Run(
        "run " + Spec() + set + " --quiet --threads 2 --checkpoint-every 1 --resume --out " + got);
    ASSERT_EQ(finish.exit_code, 0) << algorithm << "\n" << finish.output;
    EXPECT_TRUE(TrialDatasets(want) == TrialDatasets(got)) << algorithm;
  }
}

}  // namespace
}  // namespace im3hrl
