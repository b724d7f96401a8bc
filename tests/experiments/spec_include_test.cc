// `include = "base.toml"` in a spec: the included file read first, this one laid over it
// (engine/spec/spec_file.h), read with the program's registry.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "engine/spec/spec.h"
#include "tests/experiments/spec_test_helpers.h"

namespace im3hrl {
namespace {

namespace fs = std::filesystem;

class SpecInclude : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("im3hrl_include_" + std::to_string(getpid()));
    fs::create_directories(dir_ / "base");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  engine::ExperimentSpec Load(const std::string& path, const engine::SpecOptions& options = {}) {
    return engine::LoadSpec(path, options, ProgramRegistry());
  }
  std::string LoadError(const std::string& path) {
    try {
      Load(path);
    } catch (const engine::InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << path << " loaded without error";
    return "";
  }

  fs::path dir_;
};

constexpr const char* kBase = R"([experiment]
name = "base"
seeds = [0, 1, 2]

[env]
type = "point_mass"
modules = ["reach", "distractor"]

[schedule]
epochs = 7
cycles = 3

[defaults]
window = 30

[[method]]
name = "A"
algorithm = "curious"

[[method]]
name = "B"
algorithm = "her_ddpg_flat"
)";

TEST_F(SpecInclude, TablesMergeKeyByKeyAndOtherValuesReplace) {
  Write("base/paper.toml", kBase);
  const std::string small = Write("small.toml", R"(include = "base/paper.toml"

[experiment]
name = "small"
seeds = [5]

[schedule]
epochs = 2

[defaults]
window = 10
)");
  const engine::ExperimentSpec spec = Load(small);
  EXPECT_EQ(spec.experiment.name, "small");
  EXPECT_EQ(spec.experiment.seeds, std::vector<int64_t>{5});  // an array replaces the base's
  ASSERT_EQ(spec.methods.size(), 2u);                         // the base's methods, untouched
  EXPECT_EQ(spec.methods[1].name, "B");
  EXPECT_EQ(spec.methods[0].schedule.epochs, 2);  // this file's key
  EXPECT_EQ(spec.methods[0].schedule.cycles, 3);  // the base's key beside it
  // The [defaults] tables merged too: the window is this file's.
  EXPECT_NE(spec.EffectiveToml().find("window = 10"), std::string::npos);
  EXPECT_EQ(spec.EffectiveToml().find("window = 30"), std::string::npos);
  // --set lays over both.
  engine::SpecOptions options;
  options.set = {"schedule.cycles=9"};
  EXPECT_EQ(Load(small, options).methods[0].schedule.cycles, 9);
}

TEST_F(SpecInclude, GivesTheEffectiveSpecOfTheSameSpecWrittenOut) {
  Write("base/paper.toml", kBase);
  const std::string small = Write("small.toml", R"(include = "base/paper.toml"
[schedule]
epochs = 2
)");
  std::string written_out = kBase;
  written_out.replace(written_out.find("epochs = 7"), 10, "epochs = 2");
  const std::string path = Write("written_out.toml", written_out);
  EXPECT_EQ(Load(small).EffectiveToml(), Load(path).EffectiveToml());
}

TEST_F(SpecInclude, AListIsReadInOrderAndIncludesNest) {
  Write("base/paper.toml", kBase);
  Write("base/middle.toml", "include = \"paper.toml\"\n[schedule]\nepochs = 4\ncycles = 5\n");
  Write("cycles.toml", "[schedule]\ncycles = 6\n");
  const std::string top = Write("top.toml", "include = [\"base/middle.toml\", \"cycles.toml\"]\n");
  const engine::ExperimentSpec spec = Load(top);
  EXPECT_EQ(spec.methods[0].schedule.epochs, 4);  // middle over paper (relative to middle's folder)
  EXPECT_EQ(spec.methods[0].schedule.cycles, 6);  // the later include over the earlier
}

TEST_F(SpecInclude, AnErrorInAnIncludedKeyNamesTheIncludedFile) {
  std::string base = kBase;
  base.replace(base.find("epochs = 7"), 10, "epoks = 7");
  const std::string paper = Write("base/paper.toml", base);
  const std::string small = Write("small.toml", "include = \"base/paper.toml\"\n");
  const std::string error = LoadError(small);
  EXPECT_NE(error.find(paper + ":10:1"), std::string::npos) << error;
  EXPECT_NE(error.find("epoks"), std::string::npos) << error;
}

TEST_F(SpecInclude, ACycleAMissingFileOrABadValueIsAnErrorAtTheInclude) {
  Write("a.toml", "include = \"b.toml\"\n");
  const std::string b = Write("b.toml", "include = \"a.toml\"\n");
  EXPECT_NE(LoadError(b).find("cycle"), std::string::npos) << LoadError(b);

  const std::string missing = Write("missing.toml", "\ninclude = \"nowhere.toml\"\n");
  const std::string error = LoadError(missing);
  EXPECT_NE(error.find(missing + ":2:"), std::string::npos) << error;
  EXPECT_NE(error.find("nowhere.toml: cannot open spec file"), std::string::npos) << error;

  const std::string number = Write("number.toml", "include = 3\n");
  EXPECT_NE(LoadError(number).find("include must be a path"), std::string::npos);
  std::string many = "include = [";
  for (int i = 0; i < 1000; ++i) many += "\"cycles.toml\", ";
  Write("cycles.toml", "[schedule]\ncycles = 6\n");
  const std::string wide = Write("wide.toml", many + "]\n");
  EXPECT_NE(LoadError(wide).find("includes at most 64 files"), std::string::npos);
  const std::string typo = Write("typo.toml", "includes = \"a.toml\"\n");
  EXPECT_NE(LoadError(typo).find("did you mean include?"), std::string::npos) << LoadError(typo);
}

// The committed 2-core paper specs include the paper-scale ones: each still names the paper's
// figure, and its effective spec re-reads to itself. (That the rewrite kept every committed
// spec's effective spec byte for byte was checked once, against the files before it.)
TEST(CommittedSpecs, EachPaperSmallFigureIncludesThePaperOne) {
  int checked = 0;
  for (const auto& entry :
       fs::directory_iterator(std::string(IM3HRL_SOURCE_DIR) + "/experiments/paper")) {
    const fs::path small =
        fs::path(IM3HRL_SOURCE_DIR) / "experiments/paper_small" / entry.path().filename();
    std::ifstream in(small);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("include = \"../paper/" + entry.path().filename().string() + "\""),
              std::string::npos)
        << small;
    engine::ExperimentSpec spec;
    try {
      spec = engine::LoadSpec(small.string(), {}, ProgramRegistry());
    } catch (const engine::InputError& e) {  // a oneDNN spec in a build without oneDNN
      if (std::string(e.what()).find("onednn") == std::string::npos) ADD_FAILURE() << e.what();
      continue;
    }
    EXPECT_EQ(spec.experiment.name.rfind("paper_small_", 0), 0u) << small;
    const std::string effective = spec.EffectiveToml();
    EXPECT_EQ(engine::ParseSpec(effective, "effective.toml", {}, ProgramRegistry()).EffectiveToml(),
              effective)
        << small;
    ++checked;
  }
  EXPECT_GE(checked, 7);
}

// Each experiments/<method>_<n>_small.toml includes experiments/<method>_<n>.toml, the same
// method at the paper's scale, and states only the 2-worker scale.
TEST(CommittedSpecs, EachSmallMethodSpecIncludesItsPaperScaleOne) {
  int checked = 0;
  for (const auto& entry :
       fs::directory_iterator(std::string(IM3HRL_SOURCE_DIR) + "/experiments")) {
    const std::string name = entry.path().filename().string();
    const std::string suffix = "_small.toml";
    if (name.size() <= suffix.size() ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    const std::string base = name.substr(0, name.size() - suffix.size()) + ".toml";
    if (!fs::exists(entry.path().parent_path() / base)) continue;  // a small-only spec
    std::ifstream in(entry.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("include = \"" + base + "\""), std::string::npos) << name;
    ++checked;
  }
  EXPECT_GE(checked, 14);
}

}  // namespace
}  // namespace im3hrl
