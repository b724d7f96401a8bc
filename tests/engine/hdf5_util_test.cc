#include "engine/results/hdf5_util.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace im3hrl::engine::h5 {
namespace {

using ::testing::HasSubstr;

class Hdf5UtilTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SilenceErrorStack();
    char pattern[] = "/tmp/im3hrl_h5_XXXXXX";
    dir_ = mkdtemp(pattern);
    file_ =
        Hid(H5Fcreate((dir_ + "/t.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    ASSERT_TRUE(file_);
  }
  void TearDown() override {
    file_.Reset();
    std::system(("rm -rf " + dir_).c_str());
  }
  hid_t root() const { return file_.get(); }

  std::string dir_;
  Hid file_;
};

TEST_F(Hdf5UtilTest, HidClosesItsIdOnceAndMovesOwnership) {
  Hid group = CreateGroup(root(), "g");
  const hid_t id = group.get();
  EXPECT_GT(H5Iis_valid(id), 0);
  Hid moved = std::move(group);
  EXPECT_FALSE(group);
  EXPECT_EQ(moved.get(), id);
  moved.Reset();
  EXPECT_FALSE(moved);
  EXPECT_LE(H5Iis_valid(id), 0);
}

TEST_F(Hdf5UtilTest, AttributesRoundTripAndAreReplacedWhenWrittenAgain) {
  WriteAttribute(root(), "text", std::string("grüße"));
  WriteAttribute(root(), "count", int64_t{1} << 40);
  WriteAttribute(root(), "ratio", 0.1);
  EXPECT_EQ(ReadStringAttribute(root(), "text"), "grüße");
  EXPECT_EQ(ReadInt64Attribute(root(), "count"), int64_t{1} << 40);
  EXPECT_EQ(ReadDoubleAttribute(root(), "ratio"), 0.1);
  WriteAttribute(root(), "text", std::string("second"));
  EXPECT_EQ(ReadStringAttribute(root(), "text"), "second");
  EXPECT_THROW(ReadStringAttribute(root(), "missing"), std::runtime_error);
}

TEST_F(Hdf5UtilTest, SmallDatasetsRoundTripBitForBit) {
  WriteStrings(root(), "names", {"reach", "", "distractor1"});
  WriteStrings(root(), "none", {});
  WriteInts(root(), "ints", {-3, 0, 7});
  const float floats[] = {0.1f, -0.0f, std::numeric_limits<float>::quiet_NaN(),
                          std::numeric_limits<float>::denorm_min()};
  const double doubles[] = {1.0 / 3.0, -1e300};
  WriteFloats(root(), "floats", floats, 4);
  WriteDoubles(root(), "doubles", doubles, 2);
  EXPECT_EQ(ReadStrings(root(), "names"), (std::vector<std::string>{"reach", "", "distractor1"}));
  EXPECT_TRUE(ReadStrings(root(), "none").empty());
  EXPECT_EQ(ReadAsDouble(root(), "ints"), (std::vector<double>{-3, 0, 7}));
  const std::vector<float> f = ReadFloats(root(), "floats");
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(std::memcmp(f.data(), floats, sizeof(floats)), 0);
  const std::vector<double> d = ReadDoubles(root(), "doubles");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(std::memcmp(d.data(), doubles, sizeof(doubles)), 0);
  // A reader that expects one precision refuses the other instead of converting.
  EXPECT_THROW(ReadFloats(root(), "doubles"), std::runtime_error);
  EXPECT_THROW(ReadDoubles(root(), "floats"), std::runtime_error);
}

TEST_F(Hdf5UtilTest, AppendableDatasetsGrowARowAtATimePastAChunk) {
  AppendableDataset table(root(), "table", ElementType::kFloat32, 3);
  AppendableDataset series(root(), "series", ElementType::kInt64, 0);
  for (int r = 0; r < 300; ++r) {  // chunks hold 256 rows
    const float row[3] = {float(r), float(r) + 0.5f, -float(r)};
    table.Append(row);
    const int64_t value = int64_t{r} * 1000;
    series.Append(&value);
  }
  EXPECT_EQ(table.rows(), 300);
  std::vector<int64_t> shape;
  const std::vector<double> values = ReadAsDouble(root(), "table", &shape);
  EXPECT_EQ(shape, (std::vector<int64_t>{300, 3}));
  EXPECT_EQ(values[299 * 3 + 1], 299.5);
  EXPECT_EQ(values[257 * 3 + 2], -257.0);
  const std::vector<double> series_values = ReadAsDouble(root(), "series", &shape);
  EXPECT_EQ(shape, std::vector<int64_t>{300});
  EXPECT_EQ(series_values[280], 280000.0);
}

// Groups made by CreateGroup list their children in creation order; a group that does not
// track it (the file's root here) lists them by name.
TEST_F(Hdf5UtilTest, GroupsListInCreationOrderAndMissingPathsDoNotExist) {
  Hid trials = CreateGroup(root(), "trials");
  CreateGroup(trials.get(), "seed_3");
  CreateGroup(trials.get(), "seed_10/nested");  // intermediate groups are created
  CreateGroup(trials.get(), "a");
  EXPECT_EQ(ChildNames(trials.get()), (std::vector<std::string>{"seed_3", "seed_10", "a"}));
  CreateGroup(root(), "b");
  EXPECT_EQ(ChildNames(root()), (std::vector<std::string>{"b", "trials"}));
  EXPECT_TRUE(Exists(root(), "trials/seed_10/nested"));
  EXPECT_FALSE(Exists(root(), "trials/seed_10/other"));
  EXPECT_FALSE(Exists(root(), "missing/nested"));  // a missing intermediate is not an error
  EXPECT_TRUE(OpenGroup(root(), "trials/seed_10/nested"));
}

TEST_F(Hdf5UtilTest, FailuresThrowNamingWhatFailed) {
  try {
    OpenGroup(root(), "missing");
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("open group missing"));
  }
  EXPECT_NO_THROW(Check(0, "fine"));
  EXPECT_THROW(Check(-1, "broken"), std::runtime_error);
  WriteInts(root(), "ints", {1});
  EXPECT_THROW(WriteInts(root(), "ints", {2}), std::runtime_error);  // already there
}

}  // namespace
}  // namespace im3hrl::engine::h5
