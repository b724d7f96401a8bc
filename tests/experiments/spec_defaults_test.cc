// The spec's [defaults] table, read with the program's registry (nested learners included).
#include "engine/spec/spec_defaults.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/spec/spec.h"
#include "tests/experiments/spec_test_helpers.h"

namespace im3hrl {
namespace {

constexpr const char* kHead = R"(
[experiment]
name = "d"
seeds = [0]

[env]
type = "point_mass"
modules = ["reach", "distractor"]

[schedule]
epochs = 1
)";

engine::ExperimentSpec Parse(const std::string& body) {
  return engine::ParseSpec(std::string(kHead) + body, "d.toml", {}, ProgramRegistry());
}

std::string ParseError(const std::string& body) {
  const std::string error = SpecError(std::string(kHead) + body, "d.toml");
  if (error.empty()) ADD_FAILURE() << "parsed without error";
  return error;
}

// The value of `key` ("ddpg.nn.backend") in method `m`'s effective TOML.
std::string ValueIn(const engine::ExperimentSpec& spec, int m, const std::string& key) {
  const toml::table root = toml::parse(spec.EffectiveToml());
  const toml::node* node = root["method"].as_array()->get(m);
  std::stringstream path(key);
  for (std::string part; node != nullptr && std::getline(path, part, '.');) {
    node = node->as_table() ? node->as_table()->get(part) : nullptr;
  }
  if (node == nullptr) return "<absent>";
  std::ostringstream out;
  node->visit([&](auto&& v) { out << v; });
  return out.str();
}

TEST(SpecDefaults, ReachEveryNestedLearnerUnlessTheMethodSetsTheKey) {
  const engine::ExperimentSpec spec = Parse(R"(
[defaults]
ddpg.norm_clip = 4.0
ensemble.learning_rate = 0.002
window = 40
high_level.ddpg.hidden_units = 32

[[method]]
name = "A"
algorithm = "im3hrl"

[[method]]
name = "B"
algorithm = "curious"
window = 20
ddpg.norm_clip = 3.0
)");
  // A: both DDPG learners (ddpg.* fits high_level.ddpg.* too), the model's ensemble, and the
  // longer default for high_level's width.
  EXPECT_EQ(ValueIn(spec, 0, "ddpg.norm_clip"), "4.0");
  EXPECT_EQ(ValueIn(spec, 0, "high_level.ddpg.norm_clip"), "4.0");
  EXPECT_EQ(ValueIn(spec, 0, "model.ensemble.learning_rate"), "0.002");
  EXPECT_EQ(ValueIn(spec, 0, "window"), "40");
  EXPECT_EQ(ValueIn(spec, 0, "high_level.ddpg.hidden_units"), "32");
  EXPECT_EQ(ValueIn(spec, 0, "ddpg.hidden_units"), "256");  // "high_level.…" does not reach it
  // B: what it sets itself wins.
  EXPECT_EQ(ValueIn(spec, 1, "window"), "20");
  EXPECT_EQ(ValueIn(spec, 1, "ddpg.norm_clip"), "3.0");
}

TEST(SpecDefaults, AreExpandedInTheEffectiveSpecAsIfWrittenInEachMethod) {
  const engine::ExperimentSpec with = Parse(R"(
[defaults]
nn.backend = "eigen"
window = 40
[[method]]
name = "A"
algorithm = "im3hrl"
[[method]]
name = "B"
algorithm = "curious"
)");
  const engine::ExperimentSpec without = Parse(R"(
[[method]]
name = "A"
algorithm = "im3hrl"
window = 40
ddpg.nn.backend = "eigen"
high_level.ddpg.nn.backend = "eigen"
model.ensemble.nn.backend = "eigen"
[[method]]
name = "B"
algorithm = "curious"
window = 40
ddpg.nn.backend = "eigen"
)");
  EXPECT_EQ(with.EffectiveToml(), without.EffectiveToml());
  EXPECT_EQ(with.EffectiveToml().find("defaults"), std::string::npos);
}

TEST(SpecDefaults, ATypoOrAWrongValueIsReportedWhereTheDefaultIsWritten) {
  // No method has a key "windw" or one ending in ".windw": line 14 of the spec (kHead + body).
  std::string e =
      ParseError("\n[defaults]\nwindw = 40\n[[method]]\nname = \"A\"\nalgorithm = \"curious\"\n");
  EXPECT_NE(e.find("d.toml:14:9"), std::string::npos) << e;
  EXPECT_NE(e.find("defaults.windw: no method has a key windw"), std::string::npos) << e;
  // A value of the wrong type is located at the default, named by the method's key.
  e = ParseError(
      "\n[defaults]\nwindow = \"forty\"\n[[method]]\nname = \"A\"\nalgorithm = \"curious\"\n");
  EXPECT_NE(e.find("d.toml:14:10"), std::string::npos) << e;
  EXPECT_NE(e.find("method.A.window"), std::string::npos) << e;
  // The keys a method owns have no defaults.
  e = ParseError(
      "\n[defaults]\nalgorithm = \"curious\"\n[[method]]\nname = \"A\"\nalgorithm = \"curious\"\n");
  EXPECT_NE(e.find("defaults.algorithm: algorithm belongs to each method"), std::string::npos) << e;
}

// A one-part default names a method's own key only: "batch_size" meant for [schedule] must not
// land in model.batch_size of every IM3HRL method (with no error, since one method "had" it).
TEST(SpecDefaults, AOnePartDefaultDoesNotReachNestedKeys) {
  const std::string e = ParseError(
      "\n[defaults]\nbatch_size = 64\n[[method]]\nname = \"A\"\nalgorithm = \"im3hrl\"\n");
  EXPECT_NE(e.find("defaults.batch_size: no method has a key batch_size"), std::string::npos) << e;
  EXPECT_NE(e.find("[schedule] and [env] keys go in those tables"), std::string::npos) << e;
  const engine::ExperimentSpec spec = Parse(
      "\n[defaults]\nmodel.batch_size = 64\n[[method]]\nname = \"A\"\nalgorithm = "
      "\"im3hrl\"\n");
  EXPECT_EQ(ValueIn(spec, 0, "model.batch_size"), "64");
}

TEST(SpecDefaults, SetReachesTheDefaultsTable) {
  engine::SpecOptions options;
  options.set = {"defaults.window=33"};
  const engine::ExperimentSpec spec =
      engine::ParseSpec(std::string(kHead) + "[[method]]\nname = \"A\"\nalgorithm = \"curious\"\n",
                        "d.toml", options, ProgramRegistry());
  EXPECT_EQ(ValueIn(spec, 0, "window"), "33");
}

// Every committed spec that uses [defaults] keeps its effective spec: for the ones rewritten
// with defaults, the expansion equals the same methods with each default written out (checked
// here by re-parsing the effective TOML, which has no [defaults], to the same text).
TEST(SpecDefaults, EveryCommittedSpecWithDefaultsRoundTripsThroughItsEffectiveSpec) {
  int checked = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(
           std::string(IM3HRL_SOURCE_DIR) + "/experiments")) {
    if (entry.path().extension() != ".toml") continue;
    std::ifstream in(entry.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find("\n[defaults]") == std::string::npos) continue;
    engine::ExperimentSpec spec;
    try {
      spec = engine::ParseSpec(text, entry.path().string(), {}, ProgramRegistry());
    } catch (const engine::InputError& e) {  // a oneDNN spec in a build without oneDNN
      if (std::string(e.what()).find("onednn") != std::string::npos) continue;
      ADD_FAILURE() << e.what();
      continue;
    }
    const std::string effective = spec.EffectiveToml();
    EXPECT_EQ(engine::ParseSpec(effective, "effective.toml", {}, ProgramRegistry()).EffectiveToml(),
              effective)
        << entry.path();
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

}  // namespace
}  // namespace im3hrl
