// End-to-end tests of the im3hrl program: exit codes, messages, result files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <sstream>
#include <thread>

#include "engine/core/build_info.h"
#include "engine/results/hdf5_util.h"
#include "engine/results/result_reader.h"
#include "tests/experiments/program_test.h"

namespace im3hrl {
namespace {

using ::testing::HasSubstr;

constexpr uint64_t kGoldenQuickHash =
    0x7d37d91de8066925ull;  // see ShortCuriousRunOnFetchIsDeterministicAndPinned

// see ShortIm3hrlRunOnFetchIsDeterministicAndPinned (worker chunks, the default)
constexpr uint64_t kGoldenIm3hrlHash = 0x4528f30acf8bffcaull;
// see Im3hrlWithOneMinibatchRelabelIsPinned (worker_chunks = false)
constexpr uint64_t kGoldenIm3hrlMinibatchHash = 0x0aacdd3d60e8909full;

// see ShortCuriousRunOnOneDnnIsDeterministicAndPinnedPerPrecision
constexpr uint64_t kGoldenOneDnnFp32Hash = 0xfd8ac2e6e0fb7d73ull;
constexpr uint64_t kGoldenOneDnnBf16Hash = 0x7923762f90c78eeaull;

using Result = ProgramResult;

class CliTest : public ProgramTest {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }

  bool Exists(const std::string& path) {
    struct stat st;
    return stat(path.c_str(), &st) == 0;
  }

  // The datasets of `spec` run with the options `set` on one thread, after checking that a run
  // with --trial-threads 2 gives the same ones.
  std::map<std::string, std::string> SameOnOneAndTwoTrialThreads(const std::string& spec,
                                                                 const std::string& set) {
    const std::string a = dir_ + "/a.h5", b = dir_ + "/b.h5";
    EXPECT_EQ(Run("run " + spec + set + " --threads 1 --out " + a + " --force").exit_code, 0);
    EXPECT_EQ(Run("run " + spec + set + " --threads 1 --trial-threads 2 --out " + b + " --force")
                  .exit_code,
              0);
    auto da = TrialDatasets(a);
    EXPECT_FALSE(da.empty());
    EXPECT_TRUE(da == TrialDatasets(b)) << spec << set;
    return da;
  }

  std::string PipelineSpec() const {
    return std::string(IM3HRL_SOURCE_DIR) + "/tests/experiments/pipeline.toml";
  }

  // Starts a pipeline run that would go on for ever (the tests stop it) writing `out`, and
  // waits (up to 10 s) until its .part file exists.
  pid_t StartEndlessRun(const std::string& out) {
    const pid_t pid = fork();
    if (pid == 0) {
      const std::string spec = PipelineSpec();
      execl(IM3HRL_BINARY, IM3HRL_BINARY, "run", spec.c_str(), "--quiet", "--threads", "1", "--set",
            "schedule.epochs=1000000", "--out", out.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; pid > 0 && i < 100 && !Exists(out + ".part"); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return pid;
  }
};

TEST_F(CliTest, VersionPrintsTheBuildFingerprint) {
  const Result r = Run("version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("isa="));
  EXPECT_THAT(r.output, HasSubstr("hdf5="));
  EXPECT_THAT(r.output, HasSubstr("parallel: OpenMP "));
  EXPECT_THAT(r.output, HasSubstr(", MPI: "));
}

TEST_F(CliTest, ValidateListsTrials) {
  const Result r = Run("validate " + PipelineSpec());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ok,"));
  EXPECT_THAT(r.output, HasSubstr("/seed_0"));
}

// Every spec under experiments/, the study folders (paper/, paper_small/, ...) included. A
// spec that names the oneDNN backend must instead be refused, with exit 2, by a build without it.
TEST_F(CliTest, EveryCommittedSpecValidates) {
  const std::string dir = std::string(IM3HRL_SOURCE_DIR) + "/experiments";
  const bool has_onednn = Run("version").output.find("onednn=none") == std::string::npos;
  int specs = 0, study_specs = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    std::ifstream in(entry.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const bool needs_onednn = text.find("\"onednn\"") != std::string::npos;
    const Result r = Run("validate " + entry.path().string());
    EXPECT_EQ(r.exit_code, needs_onednn && !has_onednn ? 2 : 0) << entry.path() << "\n" << r.output;
    ++specs;
    if (entry.path().parent_path().filename().string().rfind("paper", 0) == 0) ++study_specs;
  }
  EXPECT_GE(specs, 10);
  EXPECT_GE(study_specs, 14);  // paper/ and paper_small/: one spec per figure of the paper's §V
}

TEST_F(CliTest, QuickRunIsBitIdenticalAcrossRunsAndThreadCounts) {
  const std::string a = dir_ + "/a.h5", b = dir_ + "/b.h5", c = dir_ + "/c.h5";
  ASSERT_EQ(Run("run " + PipelineSpec() + " --quiet --threads 1 --out " + a).exit_code, 0);
  ASSERT_EQ(Run("run " + PipelineSpec() + " --quiet --threads 1 --out " + b).exit_code, 0);
  ASSERT_EQ(Run("run " + PipelineSpec() + " --quiet --threads 2 --out " + c).exit_code, 0);
  const auto da = TrialDatasets(a), db = TrialDatasets(b), dc = TrialDatasets(c);
  EXPECT_GT(da.size(), 10u);
  EXPECT_TRUE(da == db) << "two runs differ";
  EXPECT_TRUE(da == dc) << "--threads 1 and --threads 2 differ";
  const engine::RunResults run = engine::ReadResults(a);
  EXPECT_EQ(run.status, engine::Status::kComplete);
  for (const auto& t : run.trials) EXPECT_EQ(t.status, engine::Status::kComplete);
}

// 64-bit FNV-1a over every /trials dataset (path and bytes, in path order).
uint64_t DatasetsHash(const std::map<std::string, std::string>& datasets) {
  uint64_t h = 0xCBF29CE484222325ull;
  for (const auto& [name, bytes] : datasets) {
    for (const std::string* part : {&name, &bytes}) {
      for (unsigned char c : *part) h = (h ^ c) * 0x100000001B3ull;
    }
  }
  return h;
}

// IM3HRL with every part active (proposals, CLP, ensemble training, FGRS rollouts; FGRS and the
// proposer by worker chunk, the default, as they share out over threads and ranks): the same
// bits at 1 thread and at 2 trial threads × 2 threads per trial, and pinned so that any change to
// its numbers is seen. The golden is this build's own output at the commit that introduced worker
// chunks (a regression pin, not a reference).
TEST_F(CliTest, ShortIm3hrlRunOnFetchIsDeterministicAndPinned) {
  const std::string spec = std::string(IM3HRL_SOURCE_DIR) + "/tests/experiments/im3hrl_fetch.toml";
  const std::string a = dir_ + "/a.h5", b = dir_ + "/b.h5";
  ASSERT_EQ(Run("run " + spec + " --quiet --threads 1 --out " + a).exit_code, 0);
  ASSERT_EQ(Run("run " + spec + " --quiet --threads 2 --trial-threads 2 --out " + b).exit_code, 0);
  const auto da = TrialDatasets(a), db = TrialDatasets(b);
  ASSERT_FALSE(da.empty());
  EXPECT_TRUE(da == db);
  // FGRS's share of rows in the last cycle: round(0.8 · 64) of each worker's 64.
  const std::string& rows = da.at("trials/IM3HRL/seed_0/train/fgrs_rows");
  ASSERT_EQ(rows.size(), 3 * sizeof(float));
  float last = 0;
  std::memcpy(&last, rows.data() + 2 * sizeof(float), sizeof(float));
  EXPECT_EQ(last, 51.0f / 64.0f);
  const uint64_t hash = DatasetsHash(da);
  const Result version = Run("version");
  if (version.output.find("isa=x86-64-v4") == std::string::npos) {
    GTEST_SKIP() << "golden hash recorded for x86-64-v4 builds; got " << std::hex << hash;
  }
  EXPECT_EQ(hash, kGoldenIm3hrlHash) << std::hex << "hash 0x" << hash;
}

// The same run with worker_chunks = false (one FGRS relabel over the whole minibatch, the
// proposer's chunks one after another: the 2-core study's runs): the same bits at 1 thread and
// at 2 trial threads, other numbers than the chunks' (one stream, not one per chunk), and pinned
// (the default's output before worker chunks became the default, so the flip of the default
// changed nothing else).
TEST_F(CliTest, Im3hrlWithOneMinibatchRelabelIsPinned) {
  const std::string spec = std::string(IM3HRL_SOURCE_DIR) + "/tests/experiments/im3hrl_fetch.toml";
  const auto da =
      SameOnOneAndTwoTrialThreads(spec, " --quiet --set method.IM3HRL.worker_chunks=false");
  ASSERT_FALSE(da.empty());
  const uint64_t hash = DatasetsHash(da);
  EXPECT_NE(hash, kGoldenIm3hrlHash);
  const Result version = Run("version");
  if (version.output.find("isa=x86-64-v4") == std::string::npos) {
    GTEST_SKIP() << "golden hash recorded for x86-64-v4 builds; got " << std::hex << hash;
  }
  EXPECT_EQ(hash, kGoldenIm3hrlMinibatchHash) << std::hex << "hash 0x" << hash;
}

// Each worker's chunk relabeled in 3 groups (fgrs_groups): 1 and 2 threads per trial give the
// same datasets (the groups, not the threads, name the streams), and other ones than 1 group.
TEST_F(CliTest, Im3hrlFgrsGroupsGiveTheSameBitsAtAnyThreadCount) {
  const std::string spec = std::string(IM3HRL_SOURCE_DIR) + "/tests/experiments/im3hrl_fetch.toml";
  const auto da = SameOnOneAndTwoTrialThreads(spec, " --quiet --set method.IM3HRL.fgrs_groups=3");
  ASSERT_FALSE(da.empty());
  const uint64_t hash = DatasetsHash(da);
  EXPECT_NE(hash, kGoldenIm3hrlHash);
  EXPECT_NE(hash, kGoldenIm3hrlMinibatchHash);
}

// A short CURIOUS run on the real Fetch env: identical datasets across runs and thread counts
// (trials and threads per trial),
// and a golden hash. The golden pins everything a result depends on — physics, task, replay,
// DDPG, curriculum, RNG streams and file layout — for this compiler and glibc, at the ISA levels
// CMake selects (x86-64-v3, -v4); a deliberate change of any of them must update it, with the
// reason.
TEST_F(CliTest, ShortCuriousRunOnFetchIsDeterministicAndPinned) {
  const std::string spec = std::string(IM3HRL_SOURCE_DIR) + "/tests/experiments/curious_fetch.toml";
  const std::string small = " --quiet";
  const std::string a = dir_ + "/a.h5", b = dir_ + "/b.h5";
  ASSERT_EQ(Run("run " + spec + small + " --threads 1 --out " + a).exit_code, 0);
  ASSERT_EQ(Run("run " + spec + small + " --threads 2 --trial-threads 3 --out " + b).exit_code, 0);
  const auto da = TrialDatasets(a), db = TrialDatasets(b);
  EXPECT_TRUE(da == db);
  const uint64_t hash = DatasetsHash(da);
  // Recorded on x86-64-v4 (the v3 build gave the same value before the per-chunk gradient sum
  // of 2026-12-17; not checked since).
  const Result version = Run("version");
  if (version.output.find("isa=x86-64-v4") == std::string::npos) {
    GTEST_SKIP() << "golden hash recorded for x86-64-v4 builds; got " << std::hex << hash;
  }
  EXPECT_EQ(hash, kGoldenQuickHash) << std::hex << "hash 0x" << hash;
}

// The same CURIOUS run with the networks on oneDNN, in fp32 and in bf16: identical datasets at 1
// and 2 threads per trial (oneDNN runs single-threaded per product whatever the caller's OpenMP
// setting), different from the Eigen run (the backend is really in use), and pinned per precision.
// oneDNN's bits depend on the kernels it dispatches to and their cache blocking, so the goldens
// hold for the machine type that recorded them (the key below: oneDNN's description and the CPU's
// cache sizes); elsewhere the test checks everything but the hash and says so. The goldens are this
// build's own output at the commit that introduced them (regression pins, not references).
TEST_F(CliTest, ShortCuriousRunOnOneDnnIsDeterministicAndPinnedPerPrecision) {
  const Result version = Run("version");
  if (version.output.find("onednn=none") != std::string::npos) {
    GTEST_SKIP() << "this build has no oneDNN backend";
  }
  const std::string spec = std::string(IM3HRL_SOURCE_DIR) + "/tests/experiments/curious_fetch.toml";
  // Recorded on the 2-vCPU AMD EPYC (Zen 5) VM: 48 KiB L1d, 1 MiB L2.
  const std::string pinned_machine =
      "onednn 2.6.3, isa avx512_core_bf16, fp32 brg:avx512_core, bf16 brg:avx512_core_bf16; "
      "L1d 49152, L2 1048576";
  const std::string machine = std::string() + "; L1d " +
                              std::to_string(sysconf(_SC_LEVEL1_DCACHE_SIZE)) + ", L2 " +
                              std::to_string(sysconf(_SC_LEVEL2_CACHE_SIZE));
  const std::map<std::string, uint64_t> goldens = {{"fp32", kGoldenOneDnnFp32Hash},
                                                   {"bf16", kGoldenOneDnnBf16Hash}};
  for (const auto& [precision, golden] : goldens) {
    const std::string set =
        " --quiet --set method.CURIOUS.ddpg.nn.backend=onednn"
        " --set method.CURIOUS.ddpg.nn.precision=" +
        precision;
    const std::string a = dir_ + "/" + precision + "_a.h5", b = dir_ + "/" + precision + "_b.h5";
    ASSERT_EQ(Run("run " + spec + set + " --threads 1 --out " + a).exit_code, 0);
    ASSERT_EQ(Run("run " + spec + set + " --threads 1 --trial-threads 2 --out " + b).exit_code, 0);
    const auto da = TrialDatasets(a), db = TrialDatasets(b);
    ASSERT_FALSE(da.empty());
    EXPECT_TRUE(da == db) << precision;
    const uint64_t hash = DatasetsHash(da);
    EXPECT_NE(hash, kGoldenQuickHash) << precision << ": the same bits as the Eigen run";
    hid_t file = H5Fopen(a.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    const std::string backends = engine::h5::ReadStringAttribute(file, "nn_backends");
    H5Fclose(file);
    EXPECT_THAT(backends, HasSubstr("onednn "));
    if (backends + machine != pinned_machine) {
      std::cout << "[ SKIPPED hash ] " << precision << " golden recorded for \"" << pinned_machine
                << "\"; this machine: \"" << backends + machine << "\", hash 0x" << std::hex << hash
                << std::dec << "\n";
      continue;
    }
    EXPECT_EQ(hash, golden) << precision << std::hex << " hash 0x" << hash;
  }
}

// Every other method, one short seeded run each (tests/experiments/method_goldens.toml): the same
// bits at 1 thread and at 3 trial threads × 2 threads per trial, and each method's datasets pinned
// by their own hash, so a change to one method's numbers names that method. The goldens are this
// build's own output at the commit that introduced them (regression pins, not references);
// docs/specs.md says how to re-pin.
TEST_F(CliTest, EveryMethodsShortRunIsDeterministicAndPinned) {
  const std::string spec =
      std::string(IM3HRL_SOURCE_DIR) + "/tests/experiments/method_goldens.toml";
  const std::string a = dir_ + "/a.h5", b = dir_ + "/b.h5";
  ASSERT_EQ(Run("run " + spec + " --quiet --threads 1 --out " + a).exit_code, 0);
  ASSERT_EQ(Run("run " + spec + " --quiet --threads 3 --trial-threads 2 --out " + b).exit_code, 0);
  const auto da = TrialDatasets(a), db = TrialDatasets(b);
  EXPECT_TRUE(da == db);
  const std::map<std::string, uint64_t> goldens = {{"M-UVFA", 0x97f42d8008de6eedull},
                                                   {"HER-flat", 0xc39ed3864f8f92afull},
                                                   {"MG-ME", 0x0e5be7814ea8ee7dull},
                                                   {"MHA", 0x22a52758743ff2beull},
                                                   {"IM3HRL-HER", 0x77946fd37522a025ull}};
  const Result version = Run("version");
  const bool pinned_isa = version.output.find("isa=x86-64-v4") != std::string::npos;
  for (const auto& [method, golden] : goldens) {
    std::map<std::string, std::string> mine;
    for (const auto& [name, bytes] : da) {
      if (name.rfind("trials/" + method + "/", 0) == 0) mine[name] = bytes;
    }
    ASSERT_FALSE(mine.empty()) << method;
    const uint64_t hash = DatasetsHash(mine);
    if (!pinned_isa) {
      std::cout << "[ SKIPPED hash ] " << method
                << ": goldens recorded for x86-64-v4 builds; hash 0x" << std::hex << hash
                << std::dec << "\n";
      continue;
    }
    EXPECT_EQ(hash, golden) << method << std::hex << " hash 0x" << hash;
  }
}

TEST_F(CliTest, ResultFileFollowsTheSchema) {
  const std::string out = dir_ + "/schema.h5";
  ASSERT_EQ(
      Run("run " + PipelineSpec() + " --quiet --seed 4 --method random-lp --out " + out).exit_code,
      0);
  hid_t file = H5Fopen(out.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  for (const char* attr : {"format", "spec", "spec_path", "git_commit", "build", "compiler",
                           "flags", "isa", "hdf5_version", "started", "finished", "status"}) {
    EXPECT_GT(H5Aexists(file, attr), 0) << attr;
  }
  EXPECT_EQ(engine::h5::ReadStringAttribute(file, "status"), "complete");
  const std::string trial = "trials/random-lp/seed_4/";
  for (const char* d :
       {"eval/episode", "eval/success", "eval/success_achievable", "curriculum/episode",
        "curriculum/C", "curriculum/LP", "curriculum/p", "train/episode"}) {
    EXPECT_TRUE(engine::h5::Exists(file, trial + d)) << d;
  }
  std::vector<int64_t> shape;
  engine::h5::ReadAsDouble(file, trial + "curriculum/p", &shape);
  EXPECT_EQ(shape, (std::vector<int64_t>{50, 3}));  // 10 epochs × 5 cycles, 3 modules
  engine::h5::ReadAsDouble(file, trial + "eval/success", &shape);
  EXPECT_EQ(shape, (std::vector<int64_t>{11, 3}));
  EXPECT_TRUE(engine::h5::Exists(file, "modules/name"));
  H5Fclose(file);
  const Result inspect = Run("inspect " + out);
  EXPECT_EQ(inspect.exit_code, 0);
  EXPECT_THAT(inspect.output, HasSubstr("status complete"));
  EXPECT_THAT(inspect.output, HasSubstr("seed_4"));
  const Result evaluate = Run("evaluate " + out);
  EXPECT_EQ(evaluate.exit_code, 0);
  // pipeline.toml: 60 balanced evaluation episodes over 3 modules.
  EXPECT_THAT(evaluate.output,
              HasSubstr("EVAL distractor1 success=0.0000 episodes=20 trial=random-lp/seed_4"));
  EXPECT_THAT(evaluate.output, HasSubstr("method=random-lp seeds=1"));
}

struct BadSpecCase {
  const char* name;
  const char* from;
  const char* to;
  const char* expected;  // location and key
};

TEST_F(CliTest, MalformedSpecsExitTwoWithLocationAndWriteNothing) {
  std::ifstream in(PipelineSpec());
  std::stringstream text;
  text << in.rdbuf();
  const std::string good = text.str();
  const BadSpecCase cases[] = {
      {"syntax", "seeds = [0, 1, 2]", "seeds = [0, 1, 2", "bad.toml:"},
      {"unknown_key", "cycles = 5", "cycle = 5", "unknown key schedule.cycle"},
      {"bad_type", "epochs = 10", "epochs = \"ten\"", "schedule.epochs must be an integer"},
      {"out_of_range", "eval_episodes = 60", "eval_episodes = -1", "schedule.eval_episodes = -1"},
  };
  for (const BadSpecCase& c : cases) {
    std::string bad = good;
    const size_t at = bad.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.name;
    bad.replace(at, std::string(c.from).size(), c.to);
    const std::string spec = Write("bad.toml", bad);
    const std::string out = dir_ + "/bad.h5";
    const Result r = Run("run " + spec + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.expected)) << c.name;
    EXPECT_THAT(r.output, ::testing::ContainsRegex("bad\\.toml:[0-9]+:[0-9]+")) << c.name;
    EXPECT_FALSE(Exists(out)) << c.name;
    EXPECT_FALSE(Exists(out + ".part")) << c.name;
  }
}

TEST_F(CliTest, BadCommandLineValuesExitTwo) {
  EXPECT_EQ(Run("run " + PipelineSpec() + " --threads 0").exit_code, 2);
  EXPECT_EQ(Run("run " + dir_ + "/missing.toml").exit_code, 2);
  const Result r = Run("run " + PipelineSpec() + " --set schedule.epoch=3 --out " + dir_ + "/x.h5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--set schedule.epoch=3"));
  EXPECT_EQ(Run("inspect " + dir_ + "/missing.h5").exit_code, 2);
}

TEST_F(CliTest, AFinishedResultIsNotReplacedWithoutForce) {
  const std::string out = dir_ + "/kept.h5";
  ASSERT_EQ(Run("run " + PipelineSpec() + " --quiet --out " + out).exit_code, 0);
  struct stat before;
  ASSERT_EQ(stat(out.c_str(), &before), 0);
  const Result again = Run("run " + PipelineSpec() + " --quiet --seed 9 --out " + out);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_THAT(again.output, HasSubstr("--force"));
  EXPECT_EQ(engine::ReadResults(out).trials[0].seed, 0);  // untouched
  EXPECT_EQ(Run("run " + PipelineSpec() + " --quiet --seed 9 --force --out " + out).exit_code, 0);
  EXPECT_EQ(engine::ReadResults(out).trials[0].seed, 9);
}

// --reuse keeps a complete file only when this build (from a clean checkout, as in CI) wrote it
// from the same effective spec; a changed spec (here --seed) always reruns.
TEST_F(CliTest, ReuseKeepsACurrentResultAndRerunsAStaleOne) {
  const std::string out = dir_ + "/reused.h5";
  ASSERT_EQ(Run("run " + PipelineSpec() + " --quiet --out " + out).exit_code, 0);
  const Result again = Run("run " + PipelineSpec() + " --reuse --force --out " + out);
  EXPECT_EQ(again.exit_code, 0);
  const bool clean = std::string(engine::GetBuildInfo().git_state) == "clean";
  EXPECT_EQ(again.output.find("up to date") != std::string::npos, clean) << again.output;
  const Result stale = Run("run " + PipelineSpec() + " --reuse --force --seed 9 --out " + out);
  EXPECT_EQ(stale.exit_code, 0);
  EXPECT_THAT(stale.output, ::testing::Not(HasSubstr("up to date")));
  EXPECT_EQ(engine::ReadResults(out).trials[0].seed, 9);
}

// --reuse-any-build keeps a complete file of the same effective spec whatever build (or
// checkout state) made it — a study carried over commits — and never one of another spec.
TEST_F(CliTest, ReuseAnyBuildKeepsACompleteFileOfTheSameSpecOnly) {
  const std::string out = dir_ + "/kept.h5";
  ASSERT_EQ(Run("run " + PipelineSpec() + " --quiet --out " + out).exit_code, 0);
  struct stat before, after;
  ASSERT_EQ(stat(out.c_str(), &before), 0);
  const Result again = Run("run " + PipelineSpec() + " --reuse-any-build --out " + out);
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_THAT(again.output, HasSubstr("is complete from the same spec (written by im3hrl "));
  ASSERT_EQ(stat(out.c_str(), &after), 0);
  EXPECT_EQ(before.st_ino, after.st_ino);  // not rewritten
  EXPECT_EQ(before.st_mtime, after.st_mtime);
  const Result other = Run("run " + PipelineSpec() + " --reuse-any-build --seed 9 --out " + out);
  EXPECT_EQ(other.exit_code, 2);  // another spec: refused without --force, file kept
  EXPECT_THAT(other.output, HasSubstr("not current"));
  EXPECT_EQ(engine::ReadResults(out).trials[0].seed, 0);
  EXPECT_EQ(
      Run("run " + PipelineSpec() + " --quiet --reuse-any-build --force --seed 9 --out " + out)
          .exit_code,
      0);
  EXPECT_EQ(engine::ReadResults(out).trials[0].seed, 9);
}

TEST_F(CliTest, ASecondRunOnTheSameFileIsRefusedWhileTheFirstWrites) {
  const std::string out = dir_ + "/busy.h5";
  const pid_t pid = StartEndlessRun(out);
  ASSERT_GT(pid, 0);
  const Result second = Run("run " + PipelineSpec() + " --quiet --out " + out);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_EQ(second.exit_code, 2);
  EXPECT_THAT(second.output, HasSubstr("another im3hrl run is writing"));
  // The first run's file was neither moved aside nor overwritten: it ends as that run's.
  EXPECT_FALSE(Exists(out + ".part.1"));
  EXPECT_EQ(engine::ReadResults(out + ".part").status,
            engine::Status::kFailed);  // interrupted by the test
}

TEST_F(CliTest, InterruptedRunStopsCleanlyAndIsMarkedFailed) {
  const std::string out = dir_ + "/interrupted.h5";
  const pid_t pid = StartEndlessRun(out);
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_FALSE(Exists(out));
  const engine::RunResults run = engine::ReadResults(out + ".part");
  EXPECT_EQ(run.status, engine::Status::kFailed);
  EXPECT_THAT(run.error, HasSubstr("interrupted"));
  EXPECT_FALSE(run.opened_while_incomplete);  // closed properly
}

TEST_F(CliTest, KilledRunLeavesAReadablePartFileMarkedRunning) {
  const std::string out = dir_ + "/killed.h5";
  const pid_t pid = StartEndlessRun(out);
  ASSERT_GT(pid, 0);
  // Wait until a few evaluations have been flushed, then kill without warning.
  const std::string part = out + ".part";
  size_t rows = 0;
  for (int i = 0; i < 100 && rows < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (!Exists(part)) continue;
    try {
      const engine::RunResults partial = engine::ReadResults(part);
      if (!partial.trials.empty()) rows = partial.trials[0].eval_episode.size();
    } catch (const std::exception&) {
    }
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_GE(rows, 3u) << "the run never flushed evaluations";
  EXPECT_FALSE(Exists(out));
  const engine::RunResults run = engine::ReadResults(part);
  EXPECT_EQ(run.status, engine::Status::kRunning);
  EXPECT_TRUE(run.opened_while_incomplete);
  EXPECT_GE(run.trials[0].eval_episode.size(), rows);

  // h5py, as an analysis script would open it.
  if (std::system("/usr/bin/python3 -c 'import h5py' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "no h5py for /usr/bin/python3";
  }
  const std::string script =
      Write("read.py",
            "import sys, h5py\n"
            "f = h5py.File(sys.argv[1], 'r', libver='latest', swmr=True)\n"
            "print(f.attrs['status'], f['trials/random-lp/seed_0/eval/success'].shape[0])\n");
  const std::string py_out = dir_ + "/py.txt";
  ASSERT_EQ(
      std::system(("/usr/bin/python3 " + script + " " + part + " > " + py_out + " 2>&1").c_str()),
      0);
  std::ifstream py(py_out);
  std::string line;
  std::getline(py, line);
  EXPECT_THAT(line, HasSubstr("running"));
}

}  // namespace
}  // namespace im3hrl
