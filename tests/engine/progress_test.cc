#include "engine/run/progress.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

namespace im3hrl::engine {
namespace {

using ::testing::HasSubstr;

TEST(Progress, PlainModeThrottlesToOneLinePerSecondButAlwaysPrintsForcedEvents) {
  std::ostringstream out;
  Progress progress(out, /*live=*/false, 1000, 2);
  for (int i = 0; i < 50; ++i) progress.Update(i * 10, 0, "epoch");
  progress.Update(500, 1, "trial done", /*force=*/true);
  progress.Finish(1000, 2);
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3);  // first update, forced, final
  EXPECT_THAT(text, HasSubstr("trials 2/2  episodes 1000/1000"));
  EXPECT_EQ(text.find('\r'), std::string::npos);
}

TEST(Progress, LiveModeRedrawsOneLine) {
  std::ostringstream out;
  Progress progress(out, /*live=*/true, 100, 1);
  progress.Update(50, 0, "half");
  progress.Finish(100, 1);
  EXPECT_THAT(out.str(), HasSubstr("\r\033[K"));
  EXPECT_THAT(out.str(), HasSubstr("ETA"));
}

TEST(FormatDuration, ShowsMinutesOrHours) {
  EXPECT_EQ(FormatDuration(65), "1:05");
  EXPECT_EQ(FormatDuration(3725), "1:02:05");
  EXPECT_EQ(FormatDuration(-1), "?");
}

}  // namespace
}  // namespace im3hrl::engine
