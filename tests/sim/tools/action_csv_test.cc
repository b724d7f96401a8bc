#include "sim/tools/action_csv.h"

#include <gtest/gtest.h>

#include <sstream>

#include "engine/core/check.h"

namespace im3hrl::sim::tools {
namespace {

std::vector<arm::Action> Parse(const std::string& text) {
  std::istringstream in(text);
  return ParseActionsCsv(in, "actions.csv");
}

std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const engine::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ActionCsvTest, ReadsRowsSkippingHeaderCommentsAndBlankLines) {
  const auto actions = Parse("dx,dy,dz,gripper\n# approach\n1, 0, -0.5, 1\n\n0,0,0,-1\n");
  ASSERT_EQ(actions.size(), 2u);
  EXPECT_EQ(actions[0], (arm::Action{1, 0, -0.5, 1}));
  EXPECT_EQ(actions[1], (arm::Action{0, 0, 0, -1}));
}

TEST(ActionCsvTest, WrongColumnCountNamesTheLine) {
  EXPECT_EQ(ErrorOf("1,0,0,0\n1,0,0\n"),
            "actions.csv:2: expected 4 comma-separated numbers (dx, dy, dz, gripper), got 3 "
            "fields");
  EXPECT_NE(ErrorOf("1,0,0,0,0\n").find("actions.csv:1: expected 4"), std::string::npos);
}

TEST(ActionCsvTest, MalformedNumberNamesLineAndColumn) {
  EXPECT_EQ(ErrorOf("1,0,0,0\n\n0,abc,0,0\n"),
            "actions.csv:3: column 2: \"abc\" is not a finite number");
  EXPECT_NE(ErrorOf("0,0,nan,0\n").find("column 3"), std::string::npos);
  EXPECT_NE(ErrorOf("0,0,,0\n").find("column 3"), std::string::npos);
}

TEST(ActionCsvTest, MissingFileIsAnInputError) {
  EXPECT_THROW(ReadActionsCsv("/nonexistent/actions.csv"), engine::InputError);
}

}  // namespace
}  // namespace im3hrl::sim::tools
