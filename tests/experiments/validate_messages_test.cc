// Every nested config's Validate message names the key as a user writes it, once: the nested
// reader reports it where it was written ("method.A.fgrs.fraction = 2: ..."), and its parent's
// re-validation does not report it again under a doubled prefix.
#include <gtest/gtest.h>

#include <string>

#include "tests/experiments/spec_test_helpers.h"

namespace im3hrl {
namespace {

constexpr const char* kSpec = R"(
[experiment]
name = "v"
seeds = [0]
[env]
type = "point_mass"
modules = ["reach", "distractor"]
[[method]]
name = "A"
algorithm = "im3hrl"
)";

std::string Error(const std::string& set) {
  engine::SpecOptions options;
  options.set = {"method.A." + set};
  return SpecError(kSpec, "v.toml", options);
}

int Count(const std::string& text, const std::string& word) {
  int n = 0;
  for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++n;
  return n;
}

TEST(ValidateMessages, EveryNestedKeyIsNamedOnceAsWritten) {
  const char* cases[] = {
      "fgrs.fraction=2",
      "fgrs.max_horizon=0",
      "fgrs.action_noise=-1.0",
      "fgrs.goal_noise=-1.0",
      "fgrs.predict=\"x\"",
      "fgrs.goal_step=\"x\"",
      "fgrs.actor=\"x\"",
      "fgrs.goal_source=\"x\"",
      "high_level.noise=-1.0",
      "high_level.env_goal_p=2.0",
      "high_level.proposal_buffer=0",
      "high_level.update_every=0",
      "high_level.training=\"x\"",
      "high_level.self_evaluation_goals=\"x\"",
      "high_level.ddpg.gamma=2.0",
      "model.train_steps=-1",
      "model.batch_size=0",
      "model.warmup_episodes=-1",
      "model.scaler_refit_cycles=0",
      "model.scaler_samples=0",
      "model.ensemble.members=0",
      "ddpg.gamma=2.0",
      "epsilon=2.0",
      "replay_k=-1",
      "relabel=\"x\"",
      "normalizer_samples=-1",
      "fgrs_groups=0",
  };
  for (const std::string set : cases) {
    const std::string key = set.substr(0, set.find('='));
    const std::string e = Error(set);
    EXPECT_EQ(Count(e, "error:"), 1) << set << "\n" << e;
    EXPECT_NE(e.find("method.A." + key + " = "), std::string::npos) << set << "\n" << e;
    const std::string last = key.substr(key.rfind('.') + 1);
    EXPECT_EQ(Count(e, "." + last + "." + last), 0) << "doubled: " << set << "\n" << e;
  }
}

// A bad choice does not hide the config's other problems: both are reported.
TEST(ValidateMessages, ABadChoiceAndAnOutOfRangeValueAreBothReported) {
  static const engine::Registry registry = experiments::BuildRegistry();
  engine::SpecOptions options;
  options.set = {"method.A.epsilon=5.0", "method.A.high_level.training=\"bogus\""};
  std::string e;
  try {
    engine::ParseSpec(kSpec, "v.toml", options, registry);
  } catch (const engine::InputError& error) {
    e = error.what();
  }
  EXPECT_NE(e.find("method.A.epsilon = 5"), std::string::npos) << e;
  EXPECT_NE(e.find("method.A.high_level.training = \"bogus\""), std::string::npos) << e;
}

// The rule that ties two keys names the key the user sets, at the method level.
TEST(ValidateMessages, NormalizerSamplesAndClippingNameTheirMethodLevelKeys) {
  const std::string e = Error("normalizer_samples=0");
  EXPECT_NE(e.find("method.A.normalizer_samples = 0: must be > 0 with fgrs.clip_to_observed"),
            std::string::npos)
      << e;
  EXPECT_EQ(e.find("learner."), std::string::npos) << e;
}

// FGRS groups split a worker's chunk: without worker chunks there is none to split.
TEST(ValidateMessages, FgrsGroupsNeedWorkerChunks) {
  const std::string e = SpecError(
      kSpec, "v.toml", {{"method.A.fgrs_groups=2", "method.A.worker_chunks=false"}, {}, {}});
  EXPECT_NE(e.find("method.A.fgrs_groups = 2: must be 1 unless worker_chunks = true"),
            std::string::npos)
      << e;
  EXPECT_EQ(SpecError(kSpec, "v.toml", {{"method.A.fgrs_groups=2"}, {}, {}}), "");
}

}  // namespace
}  // namespace im3hrl
