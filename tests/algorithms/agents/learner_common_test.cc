#include "algorithms/agents/learner_common.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace im3hrl::algorithms::agents {
namespace {

TEST(UpdateAverages, MeansOverTheCycleAndNanWithoutUpdates) {
  UpdateAverages averages;
  for (float v : averages.Means()) EXPECT_TRUE(std::isnan(v));
  averages.Add({1.0, -2.0, -3.0, -4.0});
  averages.Add({3.0, -4.0, -5.0, -6.0});
  EXPECT_EQ(averages.Means(), (std::vector<float>{2.0f, -3.0f, -4.0f, -5.0f}));
  EXPECT_EQ(UpdateAverages::Names().size(), 4u);
}

TEST(UpdateAverages, ADivergedLearnerFailsTheTrial) {
  UpdateAverages averages;
  EXPECT_THROW(averages.Add({std::numeric_limits<double>::quiet_NaN(), 0, 0, 0}),
               std::runtime_error);
  EXPECT_THROW(averages.Add({0, std::numeric_limits<double>::infinity(), 0, 0}),
               std::runtime_error);
}

}  // namespace
}  // namespace im3hrl::algorithms::agents
