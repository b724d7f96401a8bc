#include "engine/run/experiment_runner.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <string>

#include "engine/results/result_reader.h"
#include "engine/spec/spec.h"
#include "tests/engine/fake_registry.h"

namespace im3hrl::engine {
namespace {

// Two methods × two seeds; "seeker" walks straight to its goals, "random" acts at random.
const char* kSpec = R"([experiment]
name = "runner"
seeds = [0, 1]

[env]
type = "fake_point"
modules = ["reach", "distractor"]
episode_steps = 10

[schedule]
epochs = 2
cycles = 3
workers = 2
envs_per_worker = 2
updates = 0
eval_episodes = 4

[[method]]
name = "random"
algorithm = "fake_agent"

[[method]]
name = "seeker"
algorithm = "fake_agent"
epsilon = 0.0
)";

bool Exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

class ExperimentRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/im3hrl_runner_XXXXXX";
    dir_ = mkdtemp(pattern);
  }
  void TearDown() override { std::system(("rm -rf " + dir_).c_str()); }

  ExperimentSpec Spec(const std::string& text = kSpec) const {
    return ParseSpec(text, "runner.toml", {}, registry_);
  }
  RunSummary Run(const ExperimentSpec& spec, const std::string& name, int threads = 1,
                 const std::atomic<bool>* stop = nullptr) const {
    RunOptions options;
    options.out_path = dir_ + "/" + name + ".h5";
    options.threads = threads;
    options.stop = stop;
    return RunExperiment(spec, registry_, options);
  }

  const Registry registry_ = fake::FakeRegistry();
  std::string dir_;
};

TEST_F(ExperimentRunnerTest, LayoutsComeFromEachMethodsEnvAndAlgorithm) {
  const std::vector<TrialLayout> layouts = TrialLayouts(Spec(), registry_);
  ASSERT_EQ(layouts.size(), 4u);  // method-major: random/0, random/1, seeker/0, seeker/1
  EXPECT_EQ(layouts[1].method, "random");
  EXPECT_EQ(layouts[1].seed, 1);
  EXPECT_EQ(layouts[2].method, "seeker");
  EXPECT_EQ(layouts[2].env_type, "fake_point");
  ASSERT_EQ(layouts[2].modules.size(), 2u);
  EXPECT_EQ(layouts[2].modules[1].name, "distractor1");
  EXPECT_EQ(layouts[2].train_metrics, std::vector<std::string>{"stored_episodes"});
}

TEST_F(ExperimentRunnerTest, ACompleteRunWritesEveryTrialAndTakesTheFinalName) {
  const RunSummary summary = Run(Spec(), "complete");
  EXPECT_TRUE(summary.complete);
  EXPECT_EQ(summary.path, dir_ + "/complete.h5");
  EXPECT_FALSE(Exists(dir_ + "/complete.h5.part"));
  ASSERT_EQ(summary.outcomes.size(), 4u);
  for (const TrialOutcome& o : summary.outcomes)
    EXPECT_EQ(o.status, engine::Status::kComplete) << o.error;

  const RunResults run = ReadResults(summary.path);
  EXPECT_EQ(run.status, engine::Status::kComplete);
  EXPECT_EQ(run.spec, Spec().EffectiveToml());
  ASSERT_EQ(run.trials.size(), 4u);
  for (const TrialResults& t : run.trials) {
    EXPECT_EQ(t.status, engine::Status::kComplete);
    ASSERT_EQ(t.eval_episode.size(), 3u);  // before training and after each of 2 epochs
    EXPECT_EQ(t.eval_episode.back(), 2 * 3 * 4);
    EXPECT_EQ(t.curriculum_rows, 2 * 3);
    EXPECT_EQ(t.train_rows, 2 * 3);
  }
  // The seeker reaches every reach goal: 2 of the 4 balanced evaluation episodes per row.
  const auto seeker_at = std::find_if(run.trials.begin(), run.trials.end(), [](const auto& t) {
    return t.method == "seeker" && t.seed == 0;
  });
  ASSERT_NE(seeker_at, run.trials.end());
  const TrialResults& seeker = *seeker_at;
  EXPECT_EQ(seeker.eval_success[2 * 2 + 0], 1.0f);
  EXPECT_EQ(seeker.eval_success[2 * 2 + 1], 0.0f);
  EXPECT_EQ(seeker.eval_episodes[2 * 2 + 0], 2);
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST_F(ExperimentRunnerTest, ResultsDoNotDependOnTheThreadCount) {
  // A wide success radius and more evaluation episodes: the random policy then succeeds now and
  // then (about 1 reach episode in 9), so the comparison is not one of zeros.
  std::string text = Replace(kSpec, "episode_steps = 10", "episode_steps = 10\nthreshold = 0.3");
  text = Replace(text, "eval_episodes = 4", "eval_episodes = 20");
  const ExperimentSpec spec = Spec(text);
  const RunResults one = ReadResults(Run(spec, "one", 1).path);
  const RunResults three = ReadResults(Run(spec, "three", 3).path);
  ASSERT_EQ(one.trials.size(), three.trials.size());
  double random_successes = 0;
  for (size_t i = 0; i < one.trials.size(); ++i) {
    EXPECT_EQ(one.trials[i].seed, three.trials[i].seed);
    EXPECT_EQ(one.trials[i].eval_success, three.trials[i].eval_success) << i;
    EXPECT_EQ(one.trials[i].eval_episodes, three.trials[i].eval_episodes) << i;
    if (one.trials[i].method == "random") {
      for (float s : one.trials[i].eval_success) random_successes += s;
    }
  }
  EXPECT_GT(random_successes, 0);
}

// Failures stay per trial: a method whose policy diverges (NaN actions) fails its trials with
// the reason, the other method's trials complete, and the file stays .part, marked failed.
TEST_F(ExperimentRunnerTest, ANonFiniteActionFailsItsTrialAndTheRunGoesOn) {
  const std::string text = std::string(kSpec) +
                           "\n[[method]]\nname = \"diverging\"\nalgorithm = \"fake_agent\"\n"
                           "nan_from_act = 25\n";
  const RunSummary summary = Run(Spec(text), "diverging", 2);
  EXPECT_FALSE(summary.complete);
  EXPECT_EQ(summary.path, dir_ + "/diverging.h5.part");
  ASSERT_EQ(summary.outcomes.size(), 6u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(summary.outcomes[i].status, engine::Status::kComplete) << i;
  for (int i = 4; i < 6; ++i) {
    EXPECT_EQ(summary.outcomes[i].status, engine::Status::kFailed);
    EXPECT_EQ(summary.outcomes[i].error.rfind("non-finite action from the agent", 0), 0u)
        << summary.outcomes[i].error;
  }
  const RunResults run = ReadResults(summary.path);
  EXPECT_EQ(run.status, engine::Status::kFailed);
  EXPECT_EQ(run.error, "diverging/seed_0: " + summary.outcomes[4].error);
  ASSERT_EQ(run.trials.size(), 6u);
  for (const TrialResults& t : run.trials) {
    if (t.method == "diverging") {
      EXPECT_EQ(t.status, engine::Status::kFailed);
      EXPECT_EQ(t.error, summary.outcomes[4 + t.seed].error);
    } else {
      EXPECT_EQ(t.status, engine::Status::kComplete);
      EXPECT_EQ(t.eval_episode.size(), 3u);  // the other trials' data is all there
    }
  }
}

// Running out of memory in a trial fails that trial with words a user reads, not "std::bad_alloc".
TEST_F(ExperimentRunnerTest, OutOfMemoryFailsItsTrialSayingSo) {
  const std::string text = std::string(kSpec) +
                           "\n[[method]]\nname = \"hungry\"\nalgorithm = \"fake_agent\"\n"
                           "bad_alloc_from_act = 10\n";
  const RunSummary summary = Run(Spec(text), "hungry", 2);
  EXPECT_FALSE(summary.complete);
  ASSERT_EQ(summary.outcomes.size(), 6u);
  for (int i = 4; i < 6; ++i) EXPECT_EQ(summary.outcomes[i].error, "out of memory") << i;
  EXPECT_EQ(ReadResults(summary.path).error, "hungry/seed_0: out of memory");
}

TEST_F(ExperimentRunnerTest, AStopRequestEndsEveryTrialAsFailedAndKeepsThePartFile) {
  const std::atomic<bool> stop{true};
  const RunSummary summary = Run(Spec(), "stopped", 2, &stop);
  EXPECT_FALSE(summary.complete);
  EXPECT_EQ(summary.path, dir_ + "/stopped.h5.part");
  EXPECT_FALSE(Exists(dir_ + "/stopped.h5"));
  for (const TrialOutcome& o : summary.outcomes) {
    EXPECT_EQ(o.status, engine::Status::kFailed);
    EXPECT_EQ(o.error, "interrupted");
  }
  const RunResults run = ReadResults(summary.path);
  EXPECT_EQ(run.status, engine::Status::kFailed);
  EXPECT_EQ(run.error, "random/seed_0: interrupted");
}

// The fake agent is registered without checkpoints (Registry::Checkpoints::kNo): checkpoints are
// refused before any file is written, rather than failing every trial at its first checkpoint.
TEST_F(ExperimentRunnerTest, CheckpointsOfAnAgentThatCannotSaveItselfAreRefusedUpFront) {
  RunOptions options;
  options.out_path = dir_ + "/refused.h5";
  options.checkpoint_every = 1;
  try {
    RunExperiment(Spec(), registry_, options);
    ADD_FAILURE() << "not refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be checkpointed yet"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(Exists(options.out_path + ".part"));
  EXPECT_FALSE(Exists(options.out_path));
}

}  // namespace
}  // namespace im3hrl::engine
