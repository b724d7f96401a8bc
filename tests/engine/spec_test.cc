#include "engine/spec/spec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/engine/fake_registry.h"

namespace im3hrl::engine {
namespace {

using ::testing::HasSubstr;

const char* kGoodSpec = R"([experiment]
name = "unit"
seeds = [0, 1]

[env]
type = "fake_point"
modules = ["reach", "distractor"]

[schedule]
epochs = 3
cycles = 2
workers = 2

[[method]]
name = "A"
algorithm = "fake_agent"
selection = "first"

[[method]]
name = "B"
algorithm = "fake_agent"
epsilon = 0.2
schedule.cycles = 5
env.episode_steps = 20
)";

ExperimentSpec Parse(const std::string& text, SpecOptions options = {}) {
  static const Registry registry = fake::FakeRegistry();
  return ParseSpec(text, "unit.toml", options, registry);
}

// Parses `text` expecting failure; returns all messages joined.
std::string ParseError(const std::string& text, SpecOptions options = {}) {
  try {
    Parse(text, options);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "spec parsed without error";
  return "";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(Spec, ParsesMethodsSeedsAndOverrides) {
  const ExperimentSpec spec = Parse(kGoodSpec);
  ASSERT_EQ(spec.methods.size(), 2u);
  EXPECT_EQ(spec.experiment.name, "unit");
  EXPECT_EQ(spec.experiment.seeds, (std::vector<int64_t>{0, 1}));
  EXPECT_EQ(spec.methods[0].schedule.cycles, 2);
  EXPECT_EQ(spec.methods[0].schedule.epochs, 3);
  EXPECT_EQ(spec.methods[1].schedule.cycles, 5);     // the method's override
  EXPECT_EQ(spec.methods[1].schedule.epochs, 3);     // inherited from [schedule]
  EXPECT_EQ(spec.methods[0].schedule.updates, 100);  // the default
  EXPECT_EQ(ExpandTrials(spec).size(), 4u);
}

TEST(Spec, EffectiveTomlRecordsEveryValueAndParsesToTheSameSpec) {
  const ExperimentSpec spec = Parse(kGoodSpec, {{"schedule.epochs=7"}, {}, {}});
  const std::string effective = spec.EffectiveToml();
  EXPECT_THAT(effective, HasSubstr("epochs = 7"));
  EXPECT_THAT(effective, HasSubstr("episode_steps = 20"));  // B's env override
  EXPECT_THAT(effective, HasSubstr("epsilon = 0.2"));
  const ExperimentSpec again = Parse(effective);
  EXPECT_EQ(again.EffectiveToml(), effective);
}

TEST(Spec, SyntaxErrorNamesFileLineAndColumn) {
  const std::string message = ParseError(Replace(kGoodSpec, "seeds = [0, 1]", "seeds = [0, 1"));
  EXPECT_THAT(message, HasSubstr("unit.toml:5:1"));
  EXPECT_THAT(message, HasSubstr("error"));
}

TEST(Spec, UnknownKeySuggestsTheClosestOne) {
  const std::string message = ParseError(Replace(kGoodSpec, "cycles = 2", "cylces = 2"));
  EXPECT_THAT(message, HasSubstr("unit.toml:11:1"));
  EXPECT_THAT(message, HasSubstr("unknown key schedule.cylces"));
  EXPECT_THAT(message, HasSubstr("did you mean schedule.cycles?"));
}

TEST(Spec, UnknownMethodParameterIsAnError) {
  const std::string message = ParseError(Replace(kGoodSpec, "epsilon = 0.2", "epsilom = 0.2"));
  EXPECT_THAT(message, HasSubstr("unknown key method.B.epsilom"));
  EXPECT_THAT(message, HasSubstr("did you mean method.B.epsilon?"));
}

TEST(Spec, WrongTypeNamesKeyAndTypes) {
  const std::string message = ParseError(Replace(kGoodSpec, "epochs = 3", "epochs = \"three\""));
  EXPECT_THAT(message, HasSubstr("unit.toml:10:10"));
  EXPECT_THAT(message, HasSubstr("schedule.epochs must be an integer, got a string"));
}

TEST(Spec, OutOfRangeValueNamesKeyValueAndLocation) {
  const std::string message = ParseError(Replace(kGoodSpec, "workers = 2", "workers = -5"));
  EXPECT_THAT(message, HasSubstr("unit.toml:12:11"));
  EXPECT_THAT(message, HasSubstr("schedule.workers = -5: must be at least 1"));
}

TEST(Spec, OutOfRangeMethodOverrideIsLocatedInTheMethod) {
  const std::string message =
      ParseError(Replace(kGoodSpec, "schedule.cycles = 5", "schedule.cycles = 0"));
  EXPECT_THAT(message, HasSubstr("unit.toml:23:19"));
  EXPECT_THAT(message, HasSubstr("schedule.cycles = 0: must be at least 1"));
}

TEST(Spec, EmptySeedListIsAnError) {
  const std::string message = ParseError(Replace(kGoodSpec, "seeds = [0, 1]", "seeds = []"));
  EXPECT_THAT(message, HasSubstr("unit.toml:3:9"));
  EXPECT_THAT(message, HasSubstr("experiment.seeds"));
  EXPECT_THAT(message, HasSubstr("at least one seed"));
}

TEST(Spec, DuplicateSeedIsAnError) {
  EXPECT_THAT(ParseError(Replace(kGoodSpec, "seeds = [0, 1]", "seeds = [1, 1]")),
              HasSubstr("is listed twice"));
}

TEST(Spec, DuplicateMethodNamesAreAnError) {
  const std::string message = ParseError(Replace(kGoodSpec, "name = \"B\"", "name = \"A\""));
  EXPECT_THAT(message, HasSubstr("unit.toml:20:8"));
  EXPECT_THAT(message, HasSubstr("duplicate method name \"A\""));
}

TEST(Spec, MethodNamesMustBeUsableAsGroupNames) {
  EXPECT_THAT(ParseError(Replace(kGoodSpec, "name = \"B\"", "name = \"B/C\"")),
              HasSubstr("may hold only letters"));
  EXPECT_EQ(Parse(Replace(kGoodSpec, "name = \"B\"", "name = \"HER+DDPG\"")).methods[1].name,
            "HER+DDPG");
}

TEST(Spec, UnknownAlgorithmAndEnvSuggestNames) {
  EXPECT_THAT(ParseError(Replace(kGoodSpec, "algorithm = \"fake_agent\"\nselection",
                                 "algorithm = \"fake_agnet\"\nselection")),
              HasSubstr("did you mean \"fake_agent\"?"));
  EXPECT_THAT(ParseError(Replace(kGoodSpec, "type = \"fake_point\"", "type = \"fakepoint\"")),
              HasSubstr("unknown environment \"fakepoint\" (did you mean \"fake_point\"?)"));
}

TEST(Spec, InvalidEnvValueIsReported) {
  EXPECT_THAT(ParseError(Replace(kGoodSpec, "\"reach\", \"distractor\"", "\"reach\", \"push\"")),
              HasSubstr("env.modules = \"push\": unknown module"));
}

TEST(Spec, SetOverridesAnExistingOrDefaultKey) {
  SpecOptions options;
  options.set = {"schedule.updates=7", "method.B.epsilon=0.3", "experiment.name=renamed"};
  const ExperimentSpec spec = Parse(kGoodSpec, options);
  EXPECT_EQ(spec.methods[0].schedule.updates, 7);
  EXPECT_EQ(spec.methods[1].schedule.updates, 7);
  EXPECT_EQ(spec.experiment.name, "renamed");
  EXPECT_THAT(spec.EffectiveToml(), HasSubstr("epsilon = 0.3"));
}

TEST(Spec, SetOfAnUnknownKeyIsAnErrorNamingTheArgument) {
  SpecOptions options;
  options.set = {"schedule.epoch=5"};
  const std::string message = ParseError(kGoodSpec, options);
  EXPECT_THAT(message, HasSubstr("--set schedule.epoch=5"));
  EXPECT_THAT(message, HasSubstr("did you mean schedule.epochs?"));
}

TEST(Spec, SetOfAnUnknownMethodOrTableIsAnError) {
  EXPECT_THAT(ParseError(kGoodSpec, {{"method.C.epsilon=1"}, {}, {}}),
              HasSubstr("no method named C"));
  EXPECT_THAT(ParseError(kGoodSpec, {{"schedul.epochs=1"}, {}, {}}),
              HasSubstr("unknown table schedul (did you mean schedule?)"));
  EXPECT_THAT(ParseError(kGoodSpec, {{"schedule.epochs"}, {}, {}}), HasSubstr("KEY=VALUE"));
}

TEST(Spec, SetWithAWrongTypeIsReported) {
  EXPECT_THAT(ParseError(kGoodSpec, {{"schedule.epochs=many"}, {}, {}}),
              HasSubstr("schedule.epochs must be an integer, got a string"));
}

TEST(Spec, MethodAndSeedSelection) {
  SpecOptions options;
  options.methods = {"B"};
  options.seeds = {5};
  const ExperimentSpec spec = Parse(kGoodSpec, options);
  ASSERT_EQ(spec.methods.size(), 1u);
  EXPECT_EQ(spec.methods[0].name, "B");
  EXPECT_EQ(spec.experiment.seeds, std::vector<int64_t>{5});
  EXPECT_THAT(ParseError(kGoodSpec, {{}, {"C"}, {}}), HasSubstr("unknown method \"C\""));
}

TEST(Spec, MissingPiecesAreReported) {
  EXPECT_THAT(ParseError("[experiment]\nname = \"x\"\nseeds = [0]\n"),
              HasSubstr("missing [[method]]"));
  EXPECT_THAT(ParseError(Replace(kGoodSpec, "name = \"unit\"\n", "")),
              HasSubstr("missing required key experiment.name"));
  EXPECT_THAT(ParseError(Replace(kGoodSpec, "type = \"fake_point\"\n", "")),
              HasSubstr("missing required key env.type"));
}

TEST(Spec, UnknownTopLevelTable) {
  EXPECT_THAT(ParseError(std::string(kGoodSpec) + "\n[shedule]\nx = 1\n"),
              HasSubstr("unknown table shedule (did you mean schedule?)"));
}

TEST(Spec, ReportsEveryProblemAtOnce) {
  std::string text = Replace(kGoodSpec, "workers = 2", "workers = 0");
  text = Replace(text, "epsilon = 0.2", "epsilon = 2.0");
  try {
    Parse(text);
    FAIL() << "parsed";
  } catch (const SpecError& e) {
    EXPECT_GE(e.messages().size(), 2u);
  }
}

TEST(Spec, PerturbationsReachTheEnvironment) {
  const std::string text = std::string(kGoodSpec) +
                           "\n[[perturbation]]\nat_episode = 100\nobject = \"point\"\n"
                           "shift = [0.05, 0.0, 0.0]\n";
  EXPECT_THAT(Parse(text).EffectiveToml(), HasSubstr("at_episode = 100"));
  EXPECT_THAT(ParseError(Replace(text, "object = \"point\"", "object = \"cube9\"")),
              HasSubstr("perturbation[0].object = \"cube9\""));
}

}  // namespace
}  // namespace im3hrl::engine
