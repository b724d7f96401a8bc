#include "engine/spec/spec_diff.h"

#include <gtest/gtest.h>

namespace im3hrl::engine {
namespace {

const char* kSpec = R"([experiment]
name = "x"
seeds = [0, 1]

[[method]]
algorithm = "curious"
name = "A"

[method.schedule]
epochs = 60

[[method]]
algorithm = "curious"
name = "B"

[method.schedule]
epochs = 60
)";

TEST(SpecDiff, EqualSpecsHaveNoDifference) { EXPECT_EQ(DescribeSpecDifference(kSpec, kSpec), ""); }

TEST(SpecDiff, NamesTheKeyTheMethodAndBothValues) {
  std::string here = kSpec;
  here.replace(here.rfind("epochs = 60"), 11, "epochs = 61");
  EXPECT_EQ(DescribeSpecDifference(kSpec, here),
            "method \"B\": schedule.epochs is 60 there, 61 here");
}

TEST(SpecDiff, KeysOnOneSideOnlyAndTheCountOfTheRest) {
  std::string here = kSpec;
  here.replace(here.find("seeds = [0, 1]"), 14, "seeds = [2]");
  here.replace(here.find("epochs = 60"), 11, "epochs = 1");
  here.replace(here.rfind("epochs = 60"), 11, "epochs = 2");
  here += "window = 3\n";
  EXPECT_EQ(DescribeSpecDifference(kSpec, here, 2),
            "experiment.seeds is [0, 1] there, [2] here; method \"A\": schedule.epochs is 60 "
            "there, 1 here (and 2 more differences)");
  EXPECT_NE(DescribeSpecDifference(here, kSpec, 10).find("window is 3 there, not here"),
            std::string::npos);
}

}  // namespace
}  // namespace im3hrl::engine
