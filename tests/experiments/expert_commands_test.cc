// `im3hrl experts` end to end: the EVAL line format, exit codes, and that the experts do what
// random actions do not. Few episodes per module keep it fast; the 200-episode figures are in
// docs/modular-fetch-arm.md.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <sstream>

#include "tests/experiments/program_test.h"

namespace im3hrl {
namespace {

using ::testing::HasSubstr;

using Result = ProgramResult;
using ExpertsCommandTest = ProgramTest;

// module -> success rate, from the EVAL lines, which must all be well formed; `order` gets the
// modules in output order.
std::map<std::string, double> EvalLines(const std::string& out, int episodes,
                                        std::vector<std::string>* order = nullptr) {
  std::map<std::string, double> rates;
  const std::regex eval("^EVAL ([a-z_0-9]+) success=([0-9.]+) episodes=([0-9]+)$");
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("EVAL", 0) != 0) continue;
    std::smatch m;
    EXPECT_TRUE(std::regex_match(line, m, eval)) << line;
    if (m.empty()) continue;
    EXPECT_EQ(std::stoi(m[3]), episodes) << line;
    rates[m[1]] = std::stod(m[2]);
    if (order != nullptr) order->push_back(m[1]);
  }
  return rates;
}

TEST_F(ExpertsCommandTest, PrintsOneEvalLinePerRequestedModuleInOrder) {
  const Result r = Run("experts --episodes 4 --modules stack,reach --seed 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> order;
  const std::map<std::string, double> rates = EvalLines(r.out, 4, &order);
  EXPECT_EQ(order, (std::vector<std::string>{"stack", "reach"}));
  for (const auto& [module, rate] : rates) {
    EXPECT_GE(rate, 0.0) << module;
    EXPECT_LE(rate, 1.0) << module;
  }
}

TEST_F(ExpertsCommandTest, CoversTheEightModuleEnvAndItsDistractors) {
  const Result r = Run("experts --episodes 2 --distractors 4 --modules reach,distractor4");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::map<std::string, double> rates = EvalLines(r.out, 2);
  ASSERT_EQ(rates.size(), 2u) << r.out;
  EXPECT_EQ(rates.at("distractor4"), 0.0);  // impossible by design
}

TEST_F(ExpertsCommandTest, SameSeedPrintsTheSameNumbers) {
  const Result a = Run("experts --episodes 3 --policy random --seed 5");
  const Result b = Run("experts --episodes 3 --policy random --seed 5");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_EQ(EvalLines(a.out, 3).size(), 4u);  // every module of the 4-module env by default
}

TEST_F(ExpertsCommandTest, RandomActionsSucceedLessOftenThanTheExperts) {
  const Result expert = Run("experts --episodes 10 --seed 1");
  const Result random = Run("experts --episodes 10 --seed 1 --policy random");
  ASSERT_EQ(expert.exit_code, 0) << expert.err;
  ASSERT_EQ(random.exit_code, 0) << random.err;
  const auto e = EvalLines(expert.out, 10), r = EvalLines(random.out, 10);
  ASSERT_EQ(e.size(), 4u);
  ASSERT_EQ(r.size(), 4u);
  for (const char* module : {"reach", "push", "pick_place", "stack"}) {
    EXPECT_GE(e.at(module), 0.8) << module;
    EXPECT_LT(r.at(module), e.at(module)) << module;
  }
  EXPECT_EQ(r.at("stack"), 0.0);
}

TEST_F(ExpertsCommandTest, BadValuesExitTwoAndSayWhatIsWrong) {
  struct Case {
    const char* args;
    const char* message;
  };
  const Case cases[] = {
      {"--episodes 0", "--episodes must be at least 1"},
      {"--episodes 1 --modules reach,juggle", "no module \"juggle\""},
      {"--episodes 1 --modules distractor1", "no module \"distractor1\""},  // 4 modules: none
      {"--episodes 1 --policy smart", "--policy must be expert or random"},
      {"--episodes 1 --distractors 3", "--distractors must be 0"},
      {"--episodes 1 --seed -1", "--seed: \"-1\" is not a seed"},
  };
  for (const Case& c : cases) {
    const Result r = Run(std::string("experts ") + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
    EXPECT_THAT(r.out, ::testing::Not(HasSubstr("EVAL"))) << c.args;
  }
  EXPECT_EQ(Run("experts --episodes").exit_code, 2);  // CLI11 parse error
}

// algorithm = "expert" in a spec: the trial loop's own evaluation shows the experts' ceiling.
TEST_F(ExpertsCommandTest, ExpertBaselineSpecRunsAndEvaluatesNearTheCeiling) {
  const std::string spec = std::string(IM3HRL_SOURCE_DIR) + "/experiments/expert_baseline.toml";
  const std::string out = dir_ + "/expert.h5";
  const Result run = Run("run " + spec +
                         " --quiet --set schedule.epochs=1 --set schedule.cycles=1"
                         " --set schedule.eval_episodes=40 --out " +
                         out);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Result evaluate = Run("evaluate " + out);
  ASSERT_EQ(evaluate.exit_code, 0) << evaluate.err;
  const std::regex eval("EVAL ([a-z_0-9]+) success=([0-9.]+) episodes=5 trial=expert/seed_0");
  int lines = 0;
  for (std::sregex_iterator it(evaluate.out.begin(), evaluate.out.end(), eval), end; it != end;
       ++it, ++lines) {
    const std::string module = (*it)[1];
    const double rate = std::stod((*it)[2]);
    if (module.rfind("distractor", 0) == 0) {
      EXPECT_EQ(rate, 0.0) << module;
    } else {
      EXPECT_GE(rate, 0.8) << module;  // 5 balanced episodes per module: at most one miss
    }
  }
  EXPECT_EQ(lines, 8) << evaluate.out;
}

}  // namespace
}  // namespace im3hrl
