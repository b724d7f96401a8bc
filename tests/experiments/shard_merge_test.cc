// End-to-end tests of `run --shard i/n` and `merge` (engine/results/result_merge.h): shards, runs
// of other seeds and runs of other methods merge into a file whose every dataset and whose spec
// equal the single run's; --method / --seed keep a subset that equals the run of that subset (a
// file split in parts that merge back into it); every refusal (overlap, a missing shard, another
// spec, another build, an unfinished input, --out among the inputs) exits 2 with the reason and
// leaves nothing at --out.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "engine/results/hdf5_util.h"
#include "engine/results/result_reader.h"
#include "tests/experiments/program_test.h"

namespace im3hrl {
namespace {

using ::testing::HasSubstr;

class ShardMergeTest : public ProgramTest {
 protected:
  // The pipeline fixture: 2 methods x 3 seeds = 6 trials, well under a second.
  std::string Spec() const {
    return std::string(IM3HRL_SOURCE_DIR) + "/tests/experiments/pipeline.toml";
  }
  std::string RunTo(const std::string& name, const std::string& extra = "") const {
    const std::string out = dir_ + "/" + name;
    const ProgramResult r =
        Run("run " + Spec() + " --quiet --threads 1 " + extra + " --out " + out);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return out;
  }
  bool Exists(const std::string& path) const {
    struct stat st;
    return stat(path.c_str(), &st) == 0;
  }
  static std::vector<std::string> TrialOrder(const engine::RunResults& run) {
    std::vector<std::string> order;
    for (const engine::TrialResults& t : run.trials) {
      order.push_back(t.method + "/" + std::to_string(t.seed));
    }
    return order;
  }
};

TEST_F(ShardMergeTest, ThreeShardsMergeIntoTheUnshardedRun) {
  const std::string full = RunTo("full.h5");
  std::string shards;
  for (int i = 0; i < 3; ++i) {
    const std::string shard =
        RunTo("s" + std::to_string(i) + ".h5", "--shard " + std::to_string(i) + "/3");
    const engine::RunResults run = engine::ReadResults(shard);
    EXPECT_EQ(run.shard, std::to_string(i) + "/3");
    EXPECT_EQ(run.trials.size(), 2u);  // trials i and i + 3 of 6
    shards += " " + shard;
  }
  const std::string merged = dir_ + "/merged.h5";
  const ProgramResult r = Run("merge" + shards + " --out " + merged);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 method(s) x 3 seed(s) = 6 trials"));
  const auto want = TrialDatasets(full), got = TrialDatasets(merged);
  EXPECT_GT(want.size(), 20u);
  EXPECT_TRUE(want == got) << "the merged shards differ from the single run";
  const engine::RunResults a = engine::ReadResults(full), b = engine::ReadResults(merged);
  EXPECT_EQ(a.spec, b.spec);  // so --reuse of the whole run recognises the merge
  EXPECT_EQ(b.shard, "");
  EXPECT_EQ(b.status, engine::Status::kComplete);
  EXPECT_EQ(TrialOrder(a), TrialOrder(b));
  EXPECT_THAT(b.merged_from, HasSubstr("shard 2/3"));
  EXPECT_FALSE(std::filesystem::exists(merged + ".lock"));  // released and removed, as a run's
  EXPECT_FALSE(std::filesystem::exists(full + ".lock"));
}

TEST_F(ShardMergeTest, RunsOfOtherSeedsMergeIntoTheRunOfAllSeeds) {
  const std::string full = RunTo("full.h5");
  const std::string first = RunTo("a.h5", "--seed 0 --seed 1");
  const std::string later = RunTo("b.h5", "--seed 2");
  const std::string merged = dir_ + "/merged.h5";
  const ProgramResult r = Run("merge " + first + " " + later + " --out " + merged);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(TrialDatasets(full) == TrialDatasets(merged));
  EXPECT_EQ(engine::ReadResults(full).spec, engine::ReadResults(merged).spec);
}

// A method added to a study later (its own `run --method`) joins the others' file: the merge of
// one file per method equals the run of both.
TEST_F(ShardMergeTest, RunsOfOtherMethodsMergeIntoTheRunOfAllMethods) {
  const std::string full = RunTo("full.h5");
  const std::string lp = RunTo("lp.h5", "--method random-lp");
  const std::string uniform = RunTo("uniform.h5", "--method random-uniform --seed 0 --seed 1");
  const std::string uniform2 = RunTo("uniform2.h5", "--method random-uniform --seed 2");
  const std::string merged = dir_ + "/merged.h5";
  const ProgramResult r = Run("merge " + lp + " " + uniform + " " + uniform2 + " --out " + merged);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 method(s) x 3 seed(s) = 6 trials"));
  EXPECT_TRUE(TrialDatasets(full) == TrialDatasets(merged));
  const engine::RunResults a = engine::ReadResults(full), b = engine::ReadResults(merged);
  EXPECT_EQ(a.spec, b.spec);
  EXPECT_EQ(TrialOrder(a), TrialOrder(b));
  // One method run with other settings in each file: refused, naming the method.
  const std::string changed =
      RunTo("changed.h5", "--method random-lp --set method.random-lp.selection=random --seed 9");
  const ProgramResult bad = Run("merge " + lp + " " + changed + " --out " + dir_ + "/bad.h5");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.output, HasSubstr("method \"random-lp\" differs between"));
  EXPECT_FALSE(Exists(dir_ + "/bad.h5"));
}

// A file split by method (to keep each part small) and by seed: each part is the file the run of
// that subset writes, and the parts merge back into the whole.
TEST_F(ShardMergeTest, KeptMethodsAndSeedsEqualTheRunOfThatSubset) {
  const std::string full = RunTo("full.h5");
  const std::string lp = RunTo("lp.h5", "--method random-lp");
  const std::string seed2 = RunTo("seed2.h5", "--seed 2");
  struct Case {
    std::string keep, run, summary;
  };
  for (const Case& c : {Case{"--method random-lp", lp, "1 method(s) x 3 seed(s) = 3 trials"},
                        Case{"--seed 2", seed2, "2 method(s) x 1 seed(s) = 2 trials"}}) {
    const std::string part = dir_ + "/part.h5";
    const ProgramResult r = Run("merge " + full + " " + c.keep + " --force --out " + part);
    ASSERT_EQ(r.exit_code, 0) << c.keep << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.summary)) << c.keep;
    const auto want = TrialDatasets(c.run), got = TrialDatasets(part);
    EXPECT_GT(want.size(), 5u) << c.keep;
    EXPECT_TRUE(want == got) << c.keep << ": the kept trials differ from the run of them";
    const engine::RunResults a = engine::ReadResults(c.run), b = engine::ReadResults(part);
    EXPECT_EQ(a.spec, b.spec) << c.keep;
    EXPECT_EQ(TrialOrder(a), TrialOrder(b)) << c.keep;
    EXPECT_EQ(b.status, engine::Status::kComplete);
  }
  // Split by method, then joined again: the whole file's datasets, spec and trial order. The
  // parts' trials carry source_* attributes, 9 in all, stored densely: HDF5's H5Ocopy crashed
  // on them, so a merged file could not be merged again.
  const std::string a = dir_ + "/a.h5", b = dir_ + "/b.h5", joined = dir_ + "/joined.h5";
  ASSERT_EQ(Run("merge " + full + " --method random-lp --out " + a).exit_code, 0);
  ASSERT_EQ(Run("merge " + full + " --method random-uniform --out " + b).exit_code, 0);
  ASSERT_EQ(Run("merge " + a + " " + b + " --out " + joined).exit_code, 0);
  EXPECT_TRUE(TrialDatasets(full) == TrialDatasets(joined));
  EXPECT_EQ(engine::ReadResults(full).spec, engine::ReadResults(joined).spec);
  EXPECT_EQ(TrialOrder(engine::ReadResults(full)), TrialOrder(engine::ReadResults(joined)));
  {  // The joined trials still name the file they were run in, not the part.
    engine::h5::Hid file(H5Fopen(joined.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    engine::h5::Hid trial = engine::h5::OpenGroup(file.get(), "trials/random-uniform/seed_2");
    EXPECT_EQ(engine::h5::ReadStringAttribute(trial.get(), "source_file"), "full.h5");
    EXPECT_EQ(engine::h5::ReadStringAttribute(trial.get(), "method"), "random-uniform");
  }
  // Seeds are kept in the order given, as a run records them.
  const std::string seed20 = dir_ + "/s20.h5";
  ASSERT_EQ(Run("merge " + full + " --seed 2 --seed 0 --out " + seed20).exit_code, 0);
  EXPECT_EQ(engine::ReadResults(seed20).spec,
            engine::ReadResults(RunTo("run20.h5", "--seed 2 --seed 0")).spec);
  // Keeping from several inputs: the kept seeds of both.
  const std::string seeds01 = RunTo("s01.h5", "--seed 0 --seed 1");
  const std::string seeds02 = dir_ + "/s02.h5";
  ASSERT_EQ(Run("merge " + seeds01 + " " + seed2 + " --seed 0 --seed 2 --out " + seeds02).exit_code,
            0);
  EXPECT_EQ(TrialOrder(engine::ReadResults(seeds02)),
            (std::vector<std::string>{"random-lp/0", "random-lp/2", "random-uniform/0",
                                      "random-uniform/2"}));
  // What no input holds is refused, naming the value and what there is; nothing is written.
  const std::string out = dir_ + "/out.h5";
  for (const auto& [keep, message] : std::vector<std::pair<std::string, std::string>>{
           {"--method nope",
            "--method nope: no input holds that method (they hold random-lp, "
            "random-uniform)"},
           {"--seed 7", "--seed 7: no input holds that seed (they hold 0, 1, 2)"},
           {"--seed 1 --seed 1", "--seed 1 is given twice"},
           {"--method random-lp --method random-lp", "--method random-lp is given twice"},
           {lp + " --method random-uniform", "lp.h5 holds none of the kept trials"}}) {
    const ProgramResult r = Run("merge " + full + " " + keep + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << keep;
    EXPECT_THAT(r.output, HasSubstr(message)) << r.output;
    EXPECT_FALSE(Exists(out)) << keep;
  }
  // A kept seed that a kept method's input lacks: the subset is incomplete.
  const std::string uniform2 = RunTo("u2.h5", "--method random-uniform --seed 2");
  const ProgramResult r = Run("merge " + lp + " " + uniform2 + " --seed 0 --seed 2 --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(
      r.output,
      HasSubstr("the inputs lack 1 of the 4 trials of the merged spec (random-uniform/seed_0)"));
  EXPECT_FALSE(Exists(out));
}

TEST_F(ShardMergeTest, EveryRefusalNamesItsReasonAndLeavesNothing) {
  const std::string s0 = RunTo("s0.h5", "--shard 0/2");
  const std::string s1 = RunTo("s1.h5", "--shard 1/2");
  const std::string other = RunTo("other.h5", "--shard 1/2 --set schedule.epochs=3");
  const std::string renamed = RunTo("renamed.h5", "--shard 1/2 --set experiment.name=other");
  const std::string out = dir_ + "/out.h5";
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {s0 + " " + s0, "is in both"},
      {s0, "at least two"},
      {s0 + " " + other, "differs between"},
      {s0 + " " + renamed, "different specs (seeds and methods aside), first difference at line"},
      {s0 + " " + dir_ + "/missing.h5", "missing.h5"},
      {s0 + " " + s1 + " " + s0, "is in both"},
  };
  for (const Case& c : cases) {
    const ProgramResult r = Run("merge " + c.args + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.message)) << c.args;
    EXPECT_FALSE(Exists(out)) << c.args;
    EXPECT_FALSE(Exists(out + ".part")) << c.args;
  }
  // A missing shard: the merged spec would name trials no input holds.
  const std::string s0of3 = RunTo("t0.h5", "--shard 0/3"), s1of3 = RunTo("t1.h5", "--shard 1/3");
  ProgramResult r = Run("merge " + s0of3 + " " + s1of3 + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("the inputs lack 2 of the 6 trials"));
  EXPECT_FALSE(Exists(out));
  // An unfinished file at OUT.part (a killed run's) is left alone.
  { std::ofstream(out + ".part") << "a killed run's trials"; }
  r = Run("merge " + s0 + " " + s1 + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("exists (the file of an unfinished run?)"));
  EXPECT_FALSE(Exists(out));
  std::ifstream kept(out + ".part");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(kept), {}), "a killed run's trials");
  std::remove((out + ".part").c_str());
  // --out among the inputs, or an existing result without --force.
  r = Run("merge " + s0 + " " + s1 + " --out " + s1);
  EXPECT_EQ(r.exit_code, 2);
  const std::string full = RunTo("full.h5");
  r = Run("merge " + s0 + " " + s1 + " --out " + full);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--force"));
  EXPECT_EQ(Run("merge " + s0 + " " + s1 + " --force --out " + full).exit_code, 0);
}

// A file written by another build: refused unless --any-build, then recorded per trial.
TEST_F(ShardMergeTest, ResultsOfAnotherBuildNeedAnyBuildAndAreRecordedPerTrial) {
  const std::string s0 = RunTo("s0.h5", "--shard 0/2");
  const std::string s1 = RunTo("s1.h5", "--shard 1/2");
  {
    engine::h5::Hid file(H5Fopen(s1.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    ASSERT_TRUE(file);
    engine::h5::WriteAttribute(file.get(), "build", std::string("im3hrl another-build"));
  }
  const std::string out = dir_ + "/out.h5";
  ProgramResult r = Run("merge " + s0 + " " + s1 + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("needs --any-build"));
  EXPECT_FALSE(Exists(out));
  r = Run("merge " + s0 + " " + s1 + " --any-build --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("from different builds"));
  const engine::RunResults merged = engine::ReadResults(out);
  EXPECT_THAT(merged.build, HasSubstr("mixed"));
  engine::h5::Hid file(H5Fopen(out.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  engine::h5::Hid trial = engine::h5::OpenGroup(file.get(), "trials/random-lp/seed_1");
  EXPECT_EQ(engine::h5::ReadStringAttribute(trial.get(), "source_build"), "im3hrl another-build");
  EXPECT_EQ(engine::h5::ReadStringAttribute(trial.get(), "source_file"), "s1.h5");
}

TEST_F(ShardMergeTest, BadShardsAreRefusedAndAShardIsNeverTakenForTheWholeRun) {
  for (const char* bad : {"3/3", "a/b", "0/0", "1", "-1/2", "0/2/3"}) {
    const ProgramResult r = Run("run " + Spec() + " --quiet --shard " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_THAT(r.output, HasSubstr("--shard " + std::string(bad))) << r.output;
  }
  const ProgramResult empty = Run("run " + Spec() + " --quiet --shard 6/7 --out " + dir_ + "/e.h5");
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_THAT(empty.output, HasSubstr("this shard has none"));
  const std::string shard = RunTo("shard.h5", "--shard 0/2");
  // The whole run must not accept the shard as done, nor another shard.
  for (const std::string& extra : {std::string(""), std::string("--shard 1/2")}) {
    const ProgramResult r =
        Run("run " + Spec() + " --quiet --reuse-any-build " + extra + " --out " + shard);
    EXPECT_EQ(r.exit_code, 2) << extra;
    EXPECT_THAT(r.output, HasSubstr("not current")) << extra;
  }
  EXPECT_EQ(
      Run("run " + Spec() + " --quiet --reuse-any-build --shard 0/2 --out " + shard).exit_code, 0);
}

}  // namespace
}  // namespace im3hrl
