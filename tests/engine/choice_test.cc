#include "engine/core/choice.h"

#include <gtest/gtest.h>

namespace im3hrl::engine {
namespace {

enum class Colour { kRed, kGreen, kBlue };
constexpr Choice<Colour> kColours[] = {
    {"red", Colour::kRed}, {"green", Colour::kGreen}, {"blue", Colour::kBlue}};

TEST(ResolveChoice, MapsEachNameToItsValue) {
  EXPECT_EQ(ResolveChoice("colour", "red", kColours), Colour::kRed);
  EXPECT_EQ(ResolveChoice("colour", "green", kColours), Colour::kGreen);
  EXPECT_EQ(ResolveChoice("colour", "blue", kColours), Colour::kBlue);
}

TEST(ResolveChoice, AnUnknownNameIsAConfigErrorThatListsTheNames) {
  try {
    ResolveChoice("colour", "Red", kColours);  // names are case-sensitive, as spec values are
    FAIL() << "\"Red\" accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "colour");
    EXPECT_EQ(e.value(), "\"Red\"");
    EXPECT_EQ(e.problem(), "must be \"red\", \"green\" or \"blue\"");
  }
  constexpr Choice<Colour> kTwo[] = {{"red", Colour::kRed}, {"blue", Colour::kBlue}};
  try {
    ResolveChoice("colour", "", kTwo);
    FAIL() << "\"\" accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.problem(), "must be \"red\" or \"blue\"");
  }
}

}  // namespace
}  // namespace im3hrl::engine
