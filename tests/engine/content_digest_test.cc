#include "engine/results/content_digest.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "engine/results/hdf5_util.h"

namespace im3hrl::engine {
namespace {

class ContentDigestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/im3hrl_digest_XXXXXX";
    dir_ = mkdtemp(pattern);
    h5::SilenceErrorStack();
  }
  void TearDown() override { std::system(("rm -rf " + dir_).c_str()); }
  // A small file like a checkpoint: attributes of three kinds, a group, datasets, an external
  // link (to a file that does not exist: the digest must not follow it).
  std::string Make(const std::string& name, double value = 0.5, float element = 2.0f) {
    const std::string path = dir_ + "/" + name;
    h5::Hid file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    h5::WriteAttribute(file.get(), "spec", std::string("[experiment]\nname = \"x\"\n"));
    h5::WriteAttribute(file.get(), "seed", int64_t{3});
    h5::WriteAttribute(file.get(), "wall_seconds", value);
    h5::Hid group = h5::CreateGroup(file.get(), "agent/actor");
    const std::vector<float> weights = {1.0f, element, 3.0f};
    h5::WriteFloats(group.get(), "w", weights.data(), weights.size());
    h5::WriteStrings(file.get(), "names", {"reach", "push"});
    H5Lcreate_external("store/block.g1.h5", "floats", group.get(), "block_0", H5P_DEFAULT,
                       H5P_DEFAULT);
    return path;
  }
  uint64_t Digest(const std::string& path, std::vector<ExternalLink>* links = nullptr) {
    h5::Hid file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    return ContentDigest(file.get(), {"content_digest"}, links);
  }
  std::string dir_;
};

TEST(Digest64, EveryByteAndTheLengthCount) {
  const std::string a = "0123456789abcdefXYZ";
  const uint64_t base = Digest64(a.data(), a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    std::string b = a;
    b[i] ^= 1;
    EXPECT_NE(Digest64(b.data(), b.size()), base) << "byte " << i;
  }
  const std::string zeros(16, '\0');
  EXPECT_NE(Digest64(zeros.data(), 8), Digest64(zeros.data(), 16));  // zero words still count
  EXPECT_NE(Digest64(a.data(), a.size(), 1), base);                  // the seed counts
  EXPECT_EQ(Digest64(a.data(), a.size()), base);
}

TEST_F(ContentDigestTest, EqualContentsGiveEqualDigestsAndAnyChangeAnother) {
  const uint64_t a = Digest(Make("a.h5"));
  EXPECT_EQ(Digest(Make("b.h5")), a);  // another file, the same contents
  EXPECT_NE(Digest(Make("c.h5", 0.25)), a);
  EXPECT_NE(Digest(Make("d.h5", 0.5, 2.5f)), a);
  // The stored digest itself is left out: storing it does not change what it covers.
  const std::string e = Make("e.h5");
  {
    h5::Hid file(H5Fopen(e.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    h5::WriteAttribute(file.get(), "content_digest", int64_t{42});
  }
  EXPECT_EQ(Digest(e), a);
  {
    h5::Hid file(H5Fopen(e.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    h5::WriteAttribute(file.get(), "extra", int64_t{1});
  }
  EXPECT_NE(Digest(e), a);
}

TEST_F(ContentDigestTest, ExternalLinksAreListedNotFollowed) {
  std::vector<ExternalLink> links;
  Digest(Make("a.h5"), &links);  // its target does not exist: following it would throw
  ASSERT_EQ(links.size(), 1u);
  EXPECT_EQ(links[0].group, "/agent/actor");
  EXPECT_EQ(links[0].name, "block_0");
  EXPECT_EQ(links[0].target, "store/block.g1.h5");
}

}  // namespace
}  // namespace im3hrl::engine
