// Faults as an operator meets them (docs/errors.md, "Faults"): a disk that fills at any moment,
// a checkpoint with changed bytes, a reader holding the unfinished file, a run folder that moved,
// a folder of the user's where the checkpoints go, an output stream that cannot be written.
// Each case asserts the exit code, the message, and that nothing written before was lost or
// changed: a run ends 0 only with a complete result equal to the uninterrupted run's. A full
// disk is made by tests/faults/enospc_preload.c (writes under a path fail with ENOSPC after a
// byte budget), so no mount or root is needed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "engine/results/output_lock.h"
#include "engine/results/result_reader.h"
#include "tests/experiments/program_test.h"

namespace im3hrl {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class FaultsTest : public ProgramTest {
 protected:
  static std::string Spec() {
    return std::string(IM3HRL_SOURCE_DIR) + "/tests/experiments/checkpoint.toml";
  }
  static std::string RunArgs(const std::string& out, int epochs, const std::string& extra = "") {
    return "run " + Spec() +
           " --quiet --threads 1 --set schedule.epochs=" + std::to_string(epochs) + " " + extra +
           " --out " + out;
  }
  // Runs the program with `env` ("NAME=value ...") in front.
  ProgramResult RunWithEnv(const std::string& env, const std::string& args) const {
    const std::string out = dir_ + "/stdout.txt", err = dir_ + "/stderr.txt";
    const std::string command =
        env + " " + std::string(IM3HRL_BINARY) + " " + args + " > " + out + " 2> " + err;
    const int status = std::system(command.c_str());
    ProgramResult result{WIFEXITED(status) ? WEXITSTATUS(status) : -1, Read(out), Read(err), ""};
    result.output = result.out + result.err;
    return result;
  }
  // A run of `epochs` with a checkpoint every epoch, SIGKILLed once trial 0 has saved its third
  // checkpoint (so its folder holds a running trial's state and episode-block files).
  void InterruptedRun(const std::string& out, int epochs) const {
    const std::string store = out + ".ckpt/trial_0.store";
    const std::string script = "( " + std::string(IM3HRL_BINARY) + " " +
                               RunArgs(out, epochs, "--checkpoint-every 1") +
                               " & p=$!; i=0; while ! ls " + store +
                               " 2>/dev/null | grep -q g3 && [ $i -lt 3000 ]; do sleep 0.01; "
                               "i=$((i+1)); done; kill -9 $p; wait $p ) 2>/dev/null";
    std::system(script.c_str());
    ASSERT_TRUE(fs::exists(out + ".ckpt/trial_0.h5")) << "no checkpoint to resume from";
  }
  static bool Complete(const std::string& path) {
    try {
      return engine::ReadResults(path).status == engine::Status::kComplete;
    } catch (const std::exception&) {
      return false;
    }
  }
  // Files a run must not leave behind, anywhere under `dir`.
  static std::vector<std::string> Litter(const std::string& dir) {
    std::vector<std::string> found;
    for (const auto& entry : fs::recursive_directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (name.size() > 4 && (name.substr(name.size() - 4) == ".tmp" ||
                              name.find(".compacting") != std::string::npos)) {
        found.push_back(entry.path().string());
      }
    }
    return found;
  }
};

#ifdef IM3HRL_FAULT_PRELOAD
// Items 0, 3 and 6 of the fault sweep: the disk fills before the file exists, while rows are
// written, during a checkpoint, while the finished copy is written. Never a signal, never exit 0
// without the complete result, never a leftover temporary file; a .part left behind is readable
// or the message says it is not.
TEST_F(FaultsTest, ADiskThatFillsAtAnyMomentNeverEndsInAFalseSuccess) {
  const std::string want = dir_ + "/want.h5";
  ASSERT_EQ(Run(RunArgs(want, 30)).exit_code, 0);
  const auto reference = TrialDatasets(want);
  int failed = 0, succeeded = 0;
  for (long budget : {0L, 2000L, 20000L, 60000L, 120000L, 200000L, 400000L, 800000L, 100000000L}) {
    SCOPED_TRACE("budget " + std::to_string(budget) + " bytes");
    const std::string run_dir = dir_ + "/disk_" + std::to_string(budget);
    fs::create_directories(run_dir);
    const std::string out = run_dir + "/x.h5";
    const ProgramResult r =
        RunWithEnv("LD_PRELOAD=" IM3HRL_FAULT_PRELOAD " IM3HRL_FAULT_PREFIX=" + run_dir +
                       " IM3HRL_FAULT_BYTES=" + std::to_string(budget),
                   RunArgs(out, 30, "--checkpoint-every 5"));
    ASSERT_GE(r.exit_code, 0) << "killed by a signal: " << r.output;
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1 || r.exit_code == 2) << r.output;
    const std::vector<std::string> litter = Litter(run_dir);
    EXPECT_TRUE(litter.empty()) << "left behind: " << litter.front();
    if (r.exit_code == 0) {
      ++succeeded;
      EXPECT_TRUE(Complete(out));
      EXPECT_TRUE(TrialDatasets(out) == reference);
      continue;
    }
    ++failed;
    EXPECT_FALSE(fs::exists(out)) << "a failed run left " << out;
    EXPECT_THAT(r.err, HasSubstr("No space left on device"));
    // A .part is kept only once it holds rows; then it is readable, or the message says not.
    if (fs::exists(out + ".part")) {
      bool readable = true;
      try {
        engine::ReadResultsIsolated(out + ".part");
      } catch (const std::exception&) {
        readable = false;
      }
      if (!readable) {
        EXPECT_THAT(r.err, HasSubstr("cannot be read"));
      }
    }
  }
  EXPECT_GE(failed, 4);     // the budgets reach into every stage of the run
  EXPECT_GE(succeeded, 1);  // and the largest lets it finish
}
#endif

// Item 4: h5py following the run (SWMR read) holds the .part when the run finishes.
TEST_F(FaultsTest, AReaderHoldingThePartDoesNotKeepTheResultFromBeingDelivered) {
  const std::string out = dir_ + "/x.h5", part = out + ".part";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string command = std::string(IM3HRL_BINARY) + " " + RunArgs(out, 150);
    execl("/bin/sh", "sh", "-c", ("exec " + command + " 2>/dev/null").c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  ASSERT_GT(pid, 0);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t reader = -1;
  for (int i = 0; i < 3000 && reader < 0; ++i) {
    reader = H5Fopen(part.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT);
    if (reader < 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GE(reader, 0) << "the run's .part never opened for reading";
  int status = 0;
  waitpid(pid, &status, 0);
  H5Fclose(reader);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_TRUE(Complete(out));
  EXPECT_FALSE(fs::exists(part));
}

// Item 1: the engine deletes only what it can prove it wrote.
TEST_F(FaultsTest, AFolderOfTheUsersWhereTheCheckpointsGoIsRefusedAndKept) {
  const std::string out = dir_ + "/x.h5", folder = out + ".ckpt";
  fs::create_directories(folder);
  std::ofstream(folder + "/notes.txt") << "mine\n";
  const ProgramResult r = Run(RunArgs(out, 3, "--checkpoint-every 1"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr(folder + " exists and was not made by im3hrl"));
  EXPECT_EQ(Read(folder + "/notes.txt"), "mine\n");
  EXPECT_FALSE(fs::exists(out + ".part"));  // refused before anything was written

  // A file of the user's put into the engine's own folder outlives the run's cleanup.
  fs::remove_all(folder);
  InterruptedRun(out, 60);
  std::ofstream(folder + "/notes.txt") << "mine\n";
  const ProgramResult resumed = Run(RunArgs(out, 60, "--checkpoint-every 1 --resume"));
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(Read(folder + "/notes.txt"), "mine\n");
  EXPECT_FALSE(fs::exists(folder + "/trial_0.h5"));

  // Item 11: a file where the folder goes.
  const std::string other = dir_ + "/y.h5";
  std::ofstream(other + ".ckpt") << "not a folder\n";
  const ProgramResult file = Run(RunArgs(other, 3, "--checkpoint-every 1"));
  EXPECT_EQ(file.exit_code, 2);
  EXPECT_THAT(file.err, HasSubstr(other + ".ckpt exists and is not a folder"));
}

// Items 2 and 7: changed bytes anywhere in a checkpoint or in an episode-block file. A resume
// either refuses (exit 2, naming the file) or — the bytes were unused — ends equal to the
// uninterrupted run; never a "complete" result that differs, never a crash.
TEST_F(FaultsTest, ACheckpointWithChangedBytesIsRefusedOrResumesExactly) {
  const std::string want = dir_ + "/want.h5";
  ASSERT_EQ(Run(RunArgs(want, 60)).exit_code, 0);
  const auto reference = TrialDatasets(want);
  const std::string saved = dir_ + "/saved";
  fs::create_directories(saved);
  InterruptedRun(saved + "/x.h5", 60);
  // The checkpoint itself, then its block files (all of them: a kill during a save may leave
  // one that the checkpoint does not link).
  std::vector<std::string> blocks;
  for (const auto& entry : fs::directory_iterator(saved + "/x.h5.ckpt/trial_0.store")) {
    blocks.push_back("trial_0.store/" + entry.path().filename().string());
  }
  ASSERT_FALSE(blocks.empty());
  const std::string part_before = Read(saved + "/x.h5.part");
  int refused_by_digest = 0;
  for (const std::vector<std::string>& targets : {std::vector<std::string>{"trial_0.h5"}, blocks}) {
    const auto size = fs::file_size(saved + "/x.h5.ckpt/" + targets.front());
    for (int k = 0; k < 8; ++k) {
      const auto offset = 48 + (size - 64) * k / 7;
      SCOPED_TRACE(targets.front() + " byte " + std::to_string(offset));
      const std::string run_dir = dir_ + "/flip";
      fs::remove_all(run_dir);
      fs::copy(saved, run_dir, fs::copy_options::recursive);
      for (const std::string& target : targets) {
        std::fstream f(run_dir + "/x.h5.ckpt/" + target,
                       std::ios::in | std::ios::out | std::ios::binary);
        f.seekg(offset);
        const char byte = static_cast<char>(f.get() ^ 0x5a);
        f.seekp(offset);
        f.put(byte);
      }
      const ProgramResult r = Run(RunArgs(run_dir + "/x.h5", 60, "--checkpoint-every 1 --resume"));
      ASSERT_GE(r.exit_code, 0) << "killed by a signal";
      if (r.exit_code == 0) {
        EXPECT_TRUE(TrialDatasets(run_dir + "/x.h5") == reference) << "resumed into another result";
        continue;
      }
      EXPECT_EQ(r.exit_code, 2) << r.output;
      EXPECT_THAT(r.err, HasSubstr("x.h5.ckpt/trial_0."));
      EXPECT_TRUE(Read(run_dir + "/x.h5.part") == part_before) << "refused after writing";
      if (r.err.find("differ") != std::string::npos) ++refused_by_digest;
    }
  }
  EXPECT_GE(refused_by_digest, 4);  // data bytes, caught by the digests
}

// Item 5 and item 11's missing block: a moved run folder resumes; a missing block file is named.
TEST_F(FaultsTest, AMovedRunFolderResumesAndAMissingBlockFileIsNamed) {
  const std::string want = dir_ + "/want.h5";
  ASSERT_EQ(Run(RunArgs(want, 60)).exit_code, 0);
  InterruptedRun(dir_ + "/before/x.h5", 60);
  fs::copy(dir_ + "/before", dir_ + "/copy", fs::copy_options::recursive);
  fs::rename(dir_ + "/before", dir_ + "/after");
  const ProgramResult r = Run(RunArgs(dir_ + "/after/x.h5", 60, "--checkpoint-every 1 --resume"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(TrialDatasets(dir_ + "/after/x.h5") == TrialDatasets(want));

  // Every block file gone (a kill during a save may leave one the checkpoint does not link).
  for (const auto& entry : fs::directory_iterator(dir_ + "/copy/x.h5.ckpt/trial_0.store")) {
    fs::remove(entry.path());
  }
  const ProgramResult missing =
      Run(RunArgs(dir_ + "/copy/x.h5", 60, "--checkpoint-every 1 --resume"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr("corrupt checkpoint: its episode block file"));
  EXPECT_THAT(missing.err, HasSubstr("trial_0.store/agent.replay.store.block_"));
}

// Items 10 and 12: a refused resume names what differs and creates nothing; a resume with no
// checkpoint says that it starts over.
TEST_F(FaultsTest, ARefusedResumeNamesTheDifferenceAndAnEmptyOneSaysItStartsOver) {
  const std::string out = dir_ + "/x.h5";
  InterruptedRun(out, 60);
  const ProgramResult r = Run(RunArgs(out, 61, "--checkpoint-every 1 --resume"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("schedule.epochs is 60 there, 61 here"));

  // Refused because another process writes the same file: no checkpoint folder appears.
  const std::string fresh = dir_ + "/fresh.h5";
  {
    const engine::OutputLock other_writer(fresh);
    const ProgramResult refused = Run(RunArgs(fresh, 3, "--checkpoint-every 1 --resume"));
    EXPECT_EQ(refused.exit_code, 2);
    EXPECT_THAT(refused.err, HasSubstr("is writing this file"));
    EXPECT_FALSE(fs::exists(fresh + ".ckpt"));
  }

  const std::string args = "run " + Spec() + " --threads 1 --set schedule.epochs=3 --resume";
  const ProgramResult empty = Run(args + " --out " + fresh);
  EXPECT_EQ(empty.exit_code, 0) << empty.output;
  EXPECT_THAT(empty.err, HasSubstr("--resume found no checkpoint"));
}

// Item 9: output that cannot be written is an error, not a silent exit 0.
TEST_F(FaultsTest, OutputThatCannotBeWrittenIsAnError) {
  const std::string err = dir_ + "/stderr.txt";
  const auto run = [&](const std::string& args_and_stdout) {
    const int status =
        std::system((std::string(IM3HRL_BINARY) + " " + args_and_stdout + " 2> " + err).c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  EXPECT_EQ(run("version > /dev/full"), 1);
  EXPECT_THAT(Read(err), HasSubstr("cannot write the output to stdout: No space left on device"));
  EXPECT_EQ(run("validate " + Spec() + " >&-"), 1);
  EXPECT_THAT(Read(err), HasSubstr("cannot write the output to stdout"));
  EXPECT_EQ(run("validate " + Spec() + " > /dev/null"), 0);  // and a good stream is fine
}

// Item 8: under a memory limit every command used to hang at exit where OpenBLAS is the
// machine's BLAS (a pool thread retrying an allocation, joined at exit). The program now runs
// with one BLAS thread. Where libblas.so.3 is the reference BLAS (scripts/install-deps.sh's
// choice) this passes either way; with libopenblas0-pthread installed it failed before (tried:
// `ulimit -v 200000; im3hrl version` never ended).
TEST_F(FaultsTest, AMemoryLimitDoesNotHangTheProgram) {
#if defined(__SANITIZE_ADDRESS__)
  // ASan reserves terabytes of shadow address space at start-up, so no sanitized program starts
  // under ulimit -v at all; the release build's run of this case is the check.
  GTEST_SKIP() << "a sanitized binary cannot start under ulimit -v";
#endif
  const std::string err = dir_ + "/stderr.txt";
  const std::string command = "ulimit -v 200000; exec timeout 60 " + std::string(IM3HRL_BINARY) +
                              " version > /dev/null 2> " + err;
  const int status = std::system(("sh -c '" + command + "'").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << Read(err);  // 124: timed out
}

}  // namespace
}  // namespace im3hrl
