// `run --mpi trials|data` under mpirun on this machine (2 ranks, --oversubscribe): both modes
// write exactly the /trials datasets of the single-process run, and refuse what they cannot do.
// Skipped in a build without MPI (the install script brings Open MPI, so CI runs them).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "tests/experiments/program_test.h"

namespace im3hrl::experiments {
namespace {

// mpirun as root (CI runs as root), shared memory between the ranks on this machine, and no
// single-copy (CMA) transfers, which containers often forbid (ptrace).
constexpr const char* kMpiEnvironment =
    "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader "
    "OMPI_MCA_btl_vader_single_copy_mechanism=none ";

#ifdef IM3HRL_MPIEXEC
constexpr const char* kMpiexec = IM3HRL_MPIEXEC;
#else
constexpr const char* kMpiexec = "";
#endif

class MpiTest : public ProgramTest {
 protected:
  void SetUp() override {
    ProgramTest::SetUp();
#ifndef IM3HRL_MPIEXEC
    GTEST_SKIP() << "this build has no MPI";
#endif
  }
  // `mpirun -np ranks im3hrl ARGS` (as root too: CI runs as root).
  ProgramResult MpiRun(int ranks, const std::string& args) const {
#ifdef IM3HRL_MPIEXEC
    const std::string out = dir_ + "/stdout.txt", err = dir_ + "/stderr.txt";
    const std::string command = std::string(kMpiEnvironment) + std::string(IM3HRL_MPIEXEC) +
                                " -np " + std::to_string(ranks) + " --oversubscribe " +
                                std::string(IM3HRL_BINARY) + " " + args + " > " + out + " 2> " +
                                err;
    const int status = std::system(command.c_str());
    ProgramResult result{WIFEXITED(status) ? WEXITSTATUS(status) : -1, Read(out), Read(err), ""};
    result.output = result.out + result.err;
    return result;
#else
    (void)ranks;
    (void)args;
    return {};
#endif
  }
  static bool Exists(const std::string& path) { return std::filesystem::exists(path); }
  static std::string Fixture(const std::string& name) {
    return std::string(IM3HRL_SOURCE_DIR) + "/tests/experiments/" + name;
  }
};

TEST_F(MpiTest, TrialsModeMergesTheRanksShardsIntoTheSingleProcessDatasets) {
  const std::string spec = Fixture("curious_fetch.toml");
  const std::string one = dir_ + "/one.h5", two = dir_ + "/two.h5";
  ASSERT_EQ(Run("run " + spec + " --quiet --threads 1 --out " + one).exit_code, 0);
  const ProgramResult r = MpiRun(2, "run " + spec + " --mpi trials --out " + two);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.err.find("wrote " + two + " (the shards of 2 ranks)"), std::string::npos) << r.err;
  const auto a = TrialDatasets(one), b = TrialDatasets(two);
  EXPECT_GT(a.size(), 20u);
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(Exists(dir_ + "/two.rank-0-of-2.h5"));  // the shards are gone once merged
  EXPECT_FALSE(Exists(dir_ + "/two.rank-1-of-2.h5"));
  // Three ranks for two trials: the third has no shard and waits for the merge.
  const std::string three = dir_ + "/three.h5";
  const ProgramResult r3 = MpiRun(3, "run " + spec + " --quiet --mpi trials --out " + three);
  ASSERT_EQ(r3.exit_code, 0) << r3.output;
  EXPECT_TRUE(TrialDatasets(three) == a);
}

// Every rank runs every trial, its block of the workers' episodes and gradient chunks; CURIOUS,
// and IM3HRL with FGRS relabelling (the model and the proposer run on each rank alike). The
// chunks go through memory the ranks share (one machine), and with --no-shared-memory as
// messages, as between machines: the chunk bytes then show in what rank 0 received.
TEST_F(MpiTest, DataModeWritesTheSingleProcessDatasetsFromRankZero) {
  for (const std::string name : {"curious_fetch.toml", "im3hrl_fetch.toml"}) {
    const std::string spec = Fixture(name);
    const std::string one = dir_ + "/one_" + name + ".h5";
    ASSERT_EQ(Run("run " + spec + " --quiet --threads 1 --out " + one).exit_code, 0) << name;
    const auto a = TrialDatasets(one);
    EXPECT_GT(a.size(), 20u) << name;
    int64_t received[2] = {0, 0};
    for (const bool messages : {false, true}) {
      const std::string two = dir_ + "/two_" + std::to_string(messages) + name + ".h5";
      const ProgramResult r = MpiRun(2, "run " + spec + " --mpi data --trial-threads 2 --out " +
                                            two + (messages ? " --no-shared-memory" : ""));
      ASSERT_EQ(r.exit_code, 0) << r.output;
      EXPECT_NE(r.err.find("each on 2 MPI ranks"), std::string::npos) << r.err;
      const size_t at = r.err.find("MPI: rank 0 received ");
      ASSERT_NE(at, std::string::npos) << r.err;
      received[messages] = std::stoll(r.err.substr(at + 21));
      EXPECT_TRUE(TrialDatasets(two) == a) << name << (messages ? ", messages" : ", shared memory");
    }
    // Episodes are messages either way; the chunks (a megabyte or more per update) only so.
    EXPECT_GT(received[1], received[0] + 1000000) << name;
  }
  // The flag is refused where it means nothing.
  const ProgramResult r = Run("run " + Fixture("curious_fetch.toml") + " --no-shared-memory");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--no-shared-memory is for --mpi data"), std::string::npos) << r.err;
}

// IM3HRL with worker_chunks = true: each rank relabels (FGRS) and trains the proposer on its
// own workers' chunks only, and rank 0 still writes the single-process datasets.
TEST_F(MpiTest, DataModeSharesFgrsAndTheProposerByWorkerChunk) {
  const std::string spec = Fixture("im3hrl_fetch.toml");
  // Each worker's chunk whole, and in 3 FGRS groups (one rank's threads would take those).
  for (const std::string groups : {"1", "3"}) {
    const std::string set =
        " --set method.IM3HRL.worker_chunks=true --set "
        "method.IM3HRL.fgrs_groups=" +
        groups;
    const std::string one = dir_ + "/one" + groups + ".h5", two = dir_ + "/two" + groups + ".h5";
    ASSERT_EQ(Run("run " + spec + set + " --quiet --threads 1 --out " + one).exit_code, 0);
    const ProgramResult r = MpiRun(2, "run " + spec + set + " --quiet --mpi data --out " + two);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto a = TrialDatasets(one);
    EXPECT_GT(a.size(), 20u);
    EXPECT_TRUE(TrialDatasets(two) == a) << "fgrs_groups = " << groups;
  }
}

// Ranks posing as several machines (--ranks-per-machine): each machine's ranks share their
// chunks in memory and pass the next machine only the sum so far, the last machine sending the
// whole sum back; machines of 2 + 2 and of 3 + 1 ranks, 4 workers, CURIOUS and IM3HRL with worker
// chunks (FGRS, the ensemble, the proposer). The single-process datasets, and rank 0 receives
// one sum per update where as messages it receives 3 of the 4 chunks.
TEST_F(MpiTest, DataModeOnSeveralMachinesPassesOnlySumsAndKeepsTheBits) {
  const std::string workers = " --set schedule.workers=4";
  for (const std::string name : {"curious_fetch.toml", "im3hrl_fetch.toml"}) {
    const std::string spec =
        Fixture(name) + workers +
        (name == "im3hrl_fetch.toml" ? " --set method.IM3HRL.worker_chunks=true" : "");
    const std::string one = dir_ + "/one_" + name + ".h5";
    ASSERT_EQ(Run("run " + spec + " --quiet --threads 1 --out " + one).exit_code, 0) << name;
    const auto a = TrialDatasets(one);
    EXPECT_GT(a.size(), 20u) << name;
    auto received = [](const ProgramResult& r) {
      const size_t at = r.err.find("MPI: rank 0 received ");
      return at == std::string::npos ? int64_t{-1} : std::stoll(r.err.substr(at + 21));
    };
    const std::string messages_out = dir_ + "/messages_" + name + ".h5";
    const ProgramResult messages =
        MpiRun(4, "run " + spec + " --mpi data --no-shared-memory --out " + messages_out);
    ASSERT_EQ(messages.exit_code, 0) << messages.output;
    for (const std::string per : {"2", "3"}) {
      const std::string out = dir_ + "/machines" + per + "_" + name + ".h5";
      const ProgramResult r =
          MpiRun(4, "run " + spec + " --mpi data --trial-threads 2 --ranks-per-machine " + per +
                        " --out " + out);
      ASSERT_EQ(r.exit_code, 0) << r.output;
      EXPECT_NE(r.err.find("each on 4 MPI ranks on 2 machines"), std::string::npos) << r.err;
      EXPECT_TRUE(TrialDatasets(out) == a) << name << ", " << per << " ranks a machine";
      // The whole sum in place of 3 chunks of the same size: under half as many bytes.
      EXPECT_GT(received(r), 0) << r.err;
      EXPECT_LT(2 * received(r), received(messages)) << name << ", " << per << " ranks a machine";
    }
  }
  // Only where ranks share memory in data mode.
  ProgramResult r = Run("run " + Fixture("curious_fetch.toml") + " --ranks-per-machine 2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--ranks-per-machine 2 is for --mpi data with shared memory"),
            std::string::npos)
      << r.err;
  r = MpiRun(2, "run " + Fixture("curious_fetch.toml") +
                    " --mpi data --no-shared-memory --ranks-per-machine 1 --out " + dir_ + "/x.h5");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

// Data mode with checkpoints (rank 0 writes them, every rank loads them): stopped by a signal to
// mpirun right after a new checkpoint, resumed, finished: the single-process datasets.
TEST_F(MpiTest, DataModeResumesFromRankZerosCheckpointsBitIdentically) {
  // CURIOUS, and IM3HRL with worker chunks (FGRS, the ensemble and the proposer active).
  const struct {
    std::string spec, budget, trial;
  } cases[] = {
      {"checkpoint.toml", " --set schedule.epochs=120 --set experiment.seeds=[0]",
       "CURIOUS/seed_0"},
      {"im3hrl_fetch.toml",
       " --set schedule.epochs=150 --set experiment.seeds=[0] --set "
       "method.IM3HRL.worker_chunks=true",
       "IM3HRL/seed_0"},
  };
  for (const auto& c : cases) {
    const std::string spec = Fixture(c.spec), budget = c.budget;
    const std::string one = dir_ + "/one_" + c.spec + ".h5", two = dir_ + "/two_" + c.spec + ".h5";
    ASSERT_EQ(Run("run " + spec + budget + " --quiet --threads 1 --out " + one).exit_code, 0);
    const std::string checkpoint = two + ".ckpt/trial_0.h5";
    const pid_t pid = fork();
    if (pid == 0) {
      const std::string command = std::string(kMpiEnvironment) + "exec " + std::string(kMpiexec) +
                                  " -np 2 --oversubscribe " + std::string(IM3HRL_BINARY) + " run " +
                                  spec + budget +
                                  " --quiet --mpi data --checkpoint-every 1 --out " + two + " > " +
                                  dir_ + "/stopped.txt 2>&1";
      execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    ASSERT_GT(pid, 0);
    for (int i = 0; i < 6000 && !Exists(checkpoint); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_TRUE(Exists(checkpoint)) << c.spec;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    kill(pid, SIGTERM);  // mpirun passes it to the ranks, which stop together
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_FALSE(Exists(two)) << c.spec << ": the run finished before it was stopped";
    const ProgramResult r = MpiRun(
        2, "run " + spec + budget + " --mpi data --checkpoint-every 1 --resume --out " + two);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.err.find(c.trial + ": resumed at epoch "), std::string::npos) << r.err;
    EXPECT_NE(Read(dir_ + "/stopped.txt").find("interrupted"), std::string::npos) << c.spec;
    const auto a = TrialDatasets(one), b = TrialDatasets(two);
    EXPECT_GT(a.size(), 10u);
    EXPECT_TRUE(a == b) << c.spec;
  }
}

TEST_F(MpiTest, RefusesWhatItCannotDoWithExit2OnEveryRank) {
  const std::string spec = Fixture("curious_fetch.toml");
  ProgramResult r = MpiRun(2, "run " + spec + " --mpi data --shard 0/2 --out " + dir_ + "/x.h5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--shard with --mpi"), std::string::npos) << r.err;
  // An existing result is refused by rank 0, and the others follow (no rank is left waiting).
  const std::string done = dir_ + "/done.h5";
  ASSERT_EQ(Run("run " + spec + " --quiet --out " + done).exit_code, 0);
  for (const std::string mode : {"data", "trials"}) {
    r = MpiRun(2, "run " + spec + " --mpi " + mode + " --out " + done);
    EXPECT_EQ(r.exit_code, 2) << mode << r.output;
    EXPECT_NE(r.err.find("--force"), std::string::npos) << mode << r.err;
  }
}

}  // namespace
}  // namespace im3hrl::experiments
