// Bad input never crashes, hangs or destroys a file: one CLI-level regression test per class of
// defect found by trying the program as a new user would (exit code, first line of stderr,
// files left as they were). Only the truncated-file case measures time (a generous bound).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "engine/results/hdf5_util.h"
#include "engine/results/result_reader.h"
#include "tests/experiments/program_test.h"

namespace im3hrl {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

class BadInputTest : public ProgramTest {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  static bool Exists(const std::string& path) {
    struct stat st;
    return stat(path.c_str(), &st) == 0;
  }
  static std::string Pipeline() {
    return std::string(IM3HRL_SOURCE_DIR) + "/tests/experiments/pipeline.toml";
  }
  static std::string Quick() { return std::string(IM3HRL_SOURCE_DIR) + "/experiments/quick.toml"; }
  // A complete one-seed pipeline result file.
  std::string GoodResult(const std::string& name) {
    const std::string out = dir_ + "/" + name;
    const ProgramResult r =
        Run("run " + Pipeline() + " --quiet --set experiment.seeds=[0] --out " + out);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return out;
  }
  // Expects exit 2 and a first stderr line containing `first_line`.
  void ExpectBadInput(const std::string& args, const std::string& first_line) {
    const ProgramResult r = Run(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_THAT(FirstLine(r.err), HasSubstr(first_line)) << args;
  }
};

// A nested table's error (ddpg.nn) was reported once per enclosing table, the outer copies
// under the wrong key at a guessed line ("method.A.ddpg.precision" at 10:1, "method.A.precision"
// at the method's line): one error, at the key as written.
TEST_F(BadInputTest, ANestedTablesErrorIsReportedOnceWhereItWasWritten) {
  const std::string spec = Write("nested.toml", R"([experiment]
name = "x"
seeds = [0]
[env]
type = "point_mass"
modules = ["reach"]
[[method]]
name = "A"
algorithm = "curious"
ddpg.nn.precision = "bf16"
)");
  const ProgramResult r = Run("validate " + spec);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.err, HasSubstr("nested.toml:10:21: error: method.A.ddpg.nn.precision = \"bf16\""));
  EXPECT_THAT(r.err, Not(HasSubstr("method.A.ddpg.precision")));
  EXPECT_THAT(r.err, Not(HasSubstr("method.A.precision")));
  const long errors = std::count(r.err.begin(), r.err.end(), '\n');
  EXPECT_EQ(errors, 1) << r.err;
}

// Class 1: products of valid ints (workers x envs_per_worker, replay capacity x workers)
// overflowed; validate said ok and run segfaulted.
TEST_F(BadInputTest, OverflowingProductsOfSpecValuesAreBadInput) {
  const std::string out = dir_ + "/x.h5";
  for (const std::string& command : {std::string("validate"), "run --out " + out}) {
    ExpectBadInput(command + " " + Pipeline() +
                       " --set schedule.workers=65536 --set schedule.envs_per_worker=65536",
                   "schedule.envs_per_worker = 65536: workers x envs_per_worker = 4294967296");
  }
  ExpectBadInput("validate " + Pipeline() + " --set schedule.epochs=2000000000" +
                     " --set schedule.cycles=2000000000",
                 "schedule.epochs = 2000000000: epochs x cycles x episodes per cycle exceeds");
  ExpectBadInput("run " + Quick() +
                     " --set method.CURIOUS.buffer_transitions=2000000000 --set "
                     "schedule.workers=1000 --set method.CURIOUS.buffer_scope=per_worker --out " +
                     out,
                 "method.CURIOUS: buffer_transitions = 2000000000: the replay store would hold");
  // Valid alone, but one rollout call would hold 8 * 10^9 transitions (the OOM killer ended it).
  ExpectBadInput("run " + Pipeline() + " --set env.episode_steps=1000000000 --out " + out,
                 "env.episode_steps = 8000000000 transitions per cycle; at most");
  EXPECT_FALSE(Exists(out));
  EXPECT_FALSE(Exists(out + ".part"));
  EXPECT_FALSE(Exists(out + ".lock"));
}

// Class 2: nan and inf passed range checks and poisoned the run.
TEST_F(BadInputTest, NonFiniteNumbersInASpecAreRefusedOnce) {
  std::ifstream in(Quick());
  std::stringstream text;
  text << in.rdbuf();
  const std::string spec = Write(
      "nan.toml",
      text.str() + "\n[[perturbation]]\nat_episode = 0\nobject = \"cube1\"\nshift = [nan, 0, 0]\n");
  const ProgramResult r = Run("validate " + spec);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(FirstLine(r.err), ::testing::MatchesRegex(
                                    ".*nan\\.toml:[0-9]+:[0-9]+: error: "
                                    "env\\.perturbation\\[0\\]\\.shift\\[0\\]: nan is not a finite "
                                    "number"));
  // No second, misleading error about the default left in place of the bad value.
  EXPECT_THAT(r.err, Not(HasSubstr("must have 3 components")));
  ExpectBadInput("validate " + Pipeline() + " --set env.threshold_m=inf",
                 "--set env.threshold_m=inf: error: env.threshold_m: inf is not a finite number");
  ExpectBadInput("validate " + Pipeline() + " --set schedule.p_eval=-inf", "is not a finite");
}

// Class 3: sizes taken from input without an upper bound (stack overflow in the TOML library,
// bad_alloc in render).
TEST_F(BadInputTest, DeepNestingAndHugeSizesAreRefusedWithoutASignal) {
  std::string header = "[x";
  for (int i = 0; i < 50000; ++i) header += ".x";
  const std::string deep = Write("deep.toml", header + "]\n");
  ExpectBadInput("validate " + deep, "deep.toml:1:");
  ExpectBadInput("validate " + deep, "keys nest deeper than 32 levels");
  std::string key = "schedule";
  for (int i = 0; i < 100; ++i) key += ".a";
  ExpectBadInput("validate " + Pipeline() + " --set " + key + "=1", "nests deeper than 32");
  std::string inline_key = "a";
  for (int i = 0; i < 100; ++i) inline_key += ".a";
  ExpectBadInput(
      "validate " + Pipeline() + " --set 'experiment.description={" + inline_key + "=1}'",
      "nest deeper");
  // 20 000 problems: listed up to a bound, the rest counted (no quadratic time, no flood).
  std::string many =
      "[experiment]\nname = \"m\"\nseeds = [0]\n[env]\ntype = \"point_mass\"\n"
      "[[method]]\nname = \"a\"\nalgorithm = \"random\"\n[method.schedule]\n";
  for (int i = 0; i < 20000; ++i) many += "k" + std::to_string(i) + " = 1\n";
  const ProgramResult flood = Run("validate " + Write("many.toml", many));
  EXPECT_EQ(flood.exit_code, 2);
  EXPECT_THAT(flood.err, HasSubstr("... and 19950 more errors"));
  EXPECT_LE(std::count(flood.err.begin(), flood.err.end(), '\n'), 51);
  const std::string big = Write("big.toml", "# " + std::string(2 << 20, 'x') + "\n");
  ExpectBadInput("validate " + big, "too large for a spec");
  const std::string png = dir_ + "/x.png";
  ExpectBadInput("render --width 100000000 --height 100000 --out " + png, "--width and --height");
  ExpectBadInput("render --width 8000 --height 8000 --frames 100 --out " + png, "pixels; at most");
  EXPECT_FALSE(Exists(png));
}

// Class 4: result files read without checks (bad_alloc, wrong numbers printed, any version
// accepted, a truncated .part hanging in HDF5's retry loop).
TEST_F(BadInputTest, ResultFilesAreCheckedBeforeTheirNumbersAreUsed) {
  const std::string good = GoodResult("good.h5");
  const auto modified = [&](const std::string& name, auto&& change) {
    const std::string path = dir_ + "/" + name;
    std::filesystem::copy_file(good, path);
    hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    EXPECT_GE(file, 0);
    change(file);
    H5Fclose(file);
    return path;
  };
  const std::string version = modified("version.h5", [](hid_t file) {
    engine::h5::WriteAttribute(file, "format_version", int64_t{99});
  });
  ExpectBadInput("inspect " + version, "format_version 99 is not supported");
  const std::string trial = "trials/random-lp/seed_0/";
  const std::string shape = modified("shape.h5", [&](hid_t file) {
    H5Ldelete(file, (trial + "eval/success").c_str(), H5P_DEFAULT);
    const std::vector<float> flat(12, 1.0f);
    engine::h5::WriteFloats(file, trial + "eval/success", flat.data(), flat.size());
  });
  ExpectBadInput("evaluate " + shape, "dataset " + trial + "eval/success has shape (12)");
  // A complete file whose series disagree in length is damaged, not cut: refused, not trimmed.
  const std::string uneven = modified("uneven.h5", [&](hid_t file) {
    const std::vector<float> values =
        engine::h5::ReadFloats(file, trial + "eval/success_achievable");
    H5Ldelete(file, (trial + "eval/success_achievable").c_str(), H5P_DEFAULT);
    engine::h5::WriteFloats(file, trial + "eval/success_achievable", values.data(),
                            values.size() - 1);
  });
  ExpectBadInput("inspect " + uneven, "the evaluation series of a finished trial differ in length");
  const std::string dims = modified("dims.h5", [&](hid_t file) {
    H5Ldelete(file, (trial + "eval/episode").c_str(), H5P_DEFAULT);
    const hsize_t size = hsize_t{1} << 40, max = H5S_UNLIMITED, chunk = 1024;
    hid_t space = H5Screate_simple(1, &size, &max);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, 1, &chunk);
    H5Dclose(H5Dcreate2(file, (trial + "eval/episode").c_str(), H5T_STD_I64LE, space, H5P_DEFAULT,
                        dcpl, H5P_DEFAULT));
    H5Pclose(dcpl);
    H5Sclose(space);
  });
  ExpectBadInput("inspect " + dims, "eval/episode");
  ExpectBadInput("inspect " + dims, "declares 1099511627776 elements");
  // Links: an external link would make the reader open whatever file a crafted result names.
  const std::string external = modified("external.h5", [&](hid_t file) {
    H5Ldelete(file, "trials/random-lp/seed_1", H5P_DEFAULT);
    H5Lcreate_external(good.c_str(), "/trials/random-lp/seed_0", file, "trials/random-lp/seed_1",
                       H5P_DEFAULT, H5P_DEFAULT);
  });
  ExpectBadInput("inspect " + external,
                 "group trials/random-lp/seed_1 is reached through a link to another file");
  const std::string soft = modified("soft.h5", [&](hid_t file) {
    H5Ldelete(file, (trial + "eval/success").c_str(), H5P_DEFAULT);
    H5Lcreate_soft("/trials/random-lp/seed_1/eval/success", file, (trial + "eval/success").c_str(),
                   H5P_DEFAULT, H5P_DEFAULT);
  });
  ExpectBadInput("evaluate " + soft, "dataset " + trial + "eval/success is reached through a soft");
#if !defined(__SANITIZE_ADDRESS__)  // under ASan the contained crash is itself a report
  // Found by the result-file fuzzer: a corrupt global-heap object makes HDF5 1.10 itself
  // segfault (H5HG_read); the CLI reads in a forked child first.
  const std::string crash = std::string(IM3HRL_SOURCE_DIR) +
                            "/tests/fuzz_regressions/result_reader/hdf5_h5hg_read_heap_overflow.h5";
  ExpectBadInput("inspect " + crash, "the HDF5 library crashed reading it");
  ExpectBadInput("evaluate " + crash, "the HDF5 library crashed reading it");
#endif

  // A .part left by a killed writer, then cut short (a copy interrupted): HDF5's SWMR reader
  // used to retry for minutes. Generous bound: 20 s, where it now fails in milliseconds.
  const std::string out = dir_ + "/killed.h5";
  const pid_t pid = fork();
  if (pid == 0) {
    execl(IM3HRL_BINARY, IM3HRL_BINARY, "run", Pipeline().c_str(), "--quiet", "--threads", "1",
          "--set", "schedule.epochs=1000000", "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  ASSERT_GT(pid, 0);
  for (int i = 0; i < 100 && !Exists(out + ".part"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // a flush or two
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  ASSERT_TRUE(Exists(out + ".part"));
  const std::string truncated = dir_ + "/truncated.h5.part";
  std::filesystem::copy_file(out + ".part", truncated);
  std::filesystem::resize_file(truncated, 5000);
  for (const char* command : {"inspect ", "evaluate "}) {
    const auto start = std::chrono::steady_clock::now();
    ExpectBadInput(command + truncated, "truncated HDF5 file (5000 bytes of the");
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));
  }
  EXPECT_EQ(std::filesystem::file_size(truncated), 5000u);
}

// Class 5: --out naming a directory, a device or a non-result file was "a finished run", and
// --force replaced it (even the spec itself) or ran everything and then failed to rename.
TEST_F(BadInputTest, OnlyAnIm3hrlResultMayBeReplacedAtOut) {
  const std::string folder = dir_ + "/folder";
  std::filesystem::create_directory(folder);
  ExpectBadInput("run " + Pipeline() + " --quiet --force --out " + folder,
                 "folder is a directory; --out must name a result file");
  EXPECT_TRUE(std::filesystem::is_empty(folder));
  EXPECT_FALSE(Exists(folder + ".part"));
  ExpectBadInput("run " + Pipeline() + " --quiet --force --out /dev/null",
                 "/dev/null is not a regular file");
  std::ifstream in(Pipeline());
  std::stringstream text;
  text << in.rdbuf();
  const std::string spec = Write("spec.toml", text.str());
  ExpectBadInput("run " + spec + " --quiet --force --set experiment.seeds=[0] --out " + spec,
                 "spec.toml exists and is not an im3hrl result file");
  EXPECT_EQ(Read(spec), text.str());
  EXPECT_FALSE(Exists(spec + ".part"));
  const std::string good = GoodResult("good.h5");
  ExpectBadInput("run " + Pipeline() + " --quiet --out " + good,
                 "good.h5 exists (an im3hrl result, status complete); use --out");
}

// Class 6: a full disk ("HDF5 error: flush") ended in a segfault in HDF5's close path instead
// of exit 1. A file-size limit stands in for the full disk (EFBIG instead of ENOSPC).
TEST_F(BadInputTest, AWriteFailureEndsInExitOneWithTheReason) {
  // Runs the 3000-epoch pipeline with a 64 KiB file-size limit; returns the first error line.
  auto limited_run = [&](const std::string& out, const char* checkpoint_every) {
    const std::string err = dir_ + "/err.txt";
    const pid_t pid = fork();
    if (pid == 0) {
      const rlimit limit{64 << 10, 64 << 10};
      setrlimit(RLIMIT_FSIZE, &limit);
      signal(SIGXFSZ, SIG_IGN);  // write() then fails with EFBIG, as it does on a full disk
      freopen(err.c_str(), "w", stderr);
      execl(IM3HRL_BINARY, IM3HRL_BINARY, "run", Pipeline().c_str(), "--quiet", "--threads", "1",
            "--set", "schedule.epochs=3000", "--checkpoint-every", checkpoint_every, "--out",
            out.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    EXPECT_GT(pid, 0);
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status)) << "ended by signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 1);
    EXPECT_FALSE(Exists(out));
    return FirstLine(Read(err));
  };
  const std::string out = dir_ + "/limited.h5";
  const std::string line = limited_run(out, "0");
  EXPECT_THAT(line, StartsWith("error: writing " + out + ".part failed: HDF5"));
  EXPECT_THAT(line, HasSubstr("(File too large)"));
  // With checkpoints (a 3000-epoch spec gets them by default) a checkpoint or the result file
  // fails first, whichever reaches the limit first: the first error is named either way (not
  // the result file's later failure to finish, which used to hide a trial's error).
  const std::string checkpointed = dir_ + "/checkpointed.h5";
  const std::string first = limited_run(checkpointed, "1");
  EXPECT_THAT(first, StartsWith("error: ")) << first;
  EXPECT_THAT(first, HasSubstr("(File too large)")) << first;
  EXPECT_THAT(first, Not(StartsWith("error: cannot reopen"))) << first;
}

// Class 7: input silently accepted or misreported.
TEST_F(BadInputTest, NothingBadIsSilentlyAcceptedOrBlamedOnTheWrongArgument) {
  const std::string empty = Write("empty.csv", "");
  const std::string header = Write("header.csv", "dx,dy,dz,gripper\n# nothing else\n");
  ExpectBadInput("trace --actions " + dir_, "it is a directory");
  ExpectBadInput("trace --actions " + empty, "empty.csv: no action rows (the file is empty)");
  ExpectBadInput("trace --actions " + header, "header.csv: no action rows (only a header");
  ExpectBadInput("validate " + Pipeline() + " --seed 18446744073709551615",
                 "--seed: 18446744073709551615 is too large");
  const ProgramResult negative = Run("validate " + Pipeline() + " --seed -1");
  EXPECT_EQ(negative.exit_code, 2);
  EXPECT_THAT(FirstLine(negative.err), StartsWith("--seed: \"-1\" is not a seed"));
  EXPECT_LT(FirstLine(negative.err).size(), 120u);  // not a 309-digit range
  ExpectBadInput("validate " + Pipeline() + " --seed 1 --seed 1",
                 "--seed 1: error: is given twice");
  ExpectBadInput("frobnicate", "unknown subcommand \"frobnicate\"");
  ExpectBadInput("bench frob", "unknown subcommand \"frob\"");
  const std::string nul = Write("nul.toml",
                                "[experiment]\nname = \"n\"\ndescription = \"a\\u0000b\"\n"
                                "seeds = [0]\n");
  ExpectBadInput("validate " + nul,
                 "nul.toml:3:15: error: experiment.description: a string must "
                 "not contain a NUL character");
  ExpectBadInput("bench env --runs 1 --steps 50 --reference-bin " + dir_ + "/none",
                 "--reference-bin " + dir_ + "/none: No such file or directory");
  ExpectBadInput("experts --episodes 1 --modules reach --modules reach",
                 "--modules: \"reach\" is listed twice");
}

// Class 8: the figure scripts printed tracebacks (exit 1) and created their output folder
// before finding the input bad.
TEST_F(BadInputTest, FigureScriptsCheckTheirInputsFirstAndExitTwo) {
  if (std::system("/usr/bin/python3 -c 'import h5py, matplotlib' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "no h5py/matplotlib for /usr/bin/python3";
  }
  const std::string good = GoodResult("good.h5");
  std::filesystem::copy_file(good, dir_ + "/short.h5");
  std::filesystem::resize_file(dir_ + "/short.h5", 3000);
  Write("empty.h5", "");
  Write("text.h5", "not hdf5\n");
  const struct {
    std::string file, message;
  } cases[] = {{dir_ + "/missing.h5", "missing.h5: no such file"},
               {dir_ + "/empty.h5", "not an HDF5 file (it is empty)"},
               {dir_ + "/text.h5", "not an HDF5 file (no HDF5 signature)"},
               {dir_ + "/short.h5", "truncated HDF5 file (3000 bytes"},
               {dir_, "is a directory"}};
  for (const char* script : {"plot_results.py", "plot_im3hrl.py"}) {
    for (const auto& c : cases) {
      const std::string out = dir_ + "/figures";
      const std::string command = "/usr/bin/python3 " + std::string(IM3HRL_SOURCE_DIR) +
                                  "/analysis/" + script + " " + c.file + " --out " + out +
                                  " > /dev/null 2> " + dir_ + "/py_err.txt";
      const int status = std::system(command.c_str());
      EXPECT_EQ(WEXITSTATUS(status), 2) << script << " " << c.file;
      const std::string err = Read(dir_ + "/py_err.txt");
      EXPECT_THAT(FirstLine(err), HasSubstr(c.message)) << script;
      EXPECT_THAT(err, Not(HasSubstr("Traceback"))) << script;
      EXPECT_FALSE(Exists(out)) << script << ": output folder created for a bad input";
    }
    // An output folder that cannot be made (its parent is a file).
    const std::string command = "/usr/bin/python3 " + std::string(IM3HRL_SOURCE_DIR) +
                                "/analysis/" + script + " " + good + " --out " + good +
                                "/figures > /dev/null 2> " + dir_ + "/py_err.txt";
    EXPECT_EQ(WEXITSTATUS(std::system(command.c_str())), 2) << script;
    EXPECT_THAT(Read(dir_ + "/py_err.txt"), Not(HasSubstr("Traceback")));
  }
}

// Class 9: "cannot open spec file", "cannot open as an HDF5 file", "cannot create ...lock"
// without the OS's reason.
TEST_F(BadInputTest, OpenFailuresSayWhy) {
  ExpectBadInput("validate " + dir_ + "/missing.toml",
                 "missing.toml: cannot open spec file: No such file or directory");
  ExpectBadInput("validate " + dir_, "cannot open spec file: it is a directory");
  ExpectBadInput("inspect " + dir_ + "/missing.h5", "cannot open: No such file or directory");
  ExpectBadInput("inspect " + dir_, "cannot open: it is a directory");
  const std::string out = dir_ + "/locked.h5";
  std::filesystem::create_directory(out + ".lock");
  ExpectBadInput("run " + Pipeline() + " --quiet --out " + out,
                 "cannot create " + out + ".lock: Is a directory");
  EXPECT_FALSE(Exists(out + ".part"));
}

}  // namespace
}  // namespace im3hrl
