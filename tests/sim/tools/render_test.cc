// The renderer draws the scene (the orange cube0 is visible at reset) and the PNG writer
// produces a file zlib can decode back to the same pixels.
#include "sim/tools/render.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <iterator>

namespace im3hrl::sim::tools {
namespace {

TEST(RenderTest, ResetFrameShowsTheOrangeCube) {
  arm::FetchArm arm;
  const arm::ArmState s = arm.Reset({{1.25, 0.62, 0}, {1.45, 0.88, 0}});
  RenderOptions options;
  options.width = 160;
  options.height = 120;
  const RgbImage image = RenderFrame(arm, s, options);
  ASSERT_EQ(image.rgb.size(), 160u * 120u * 3u);
  int orange = 0;
  for (size_t i = 0; i < image.rgb.size(); i += 3) {
    orange += image.rgb[i] > 150 && image.rgb[i + 1] > 60 && image.rgb[i + 1] < 130 &&
              image.rgb[i + 2] < 40;
  }
  EXPECT_GT(orange, 10) << "cube0 not visible";
}

TEST(RenderTest, PngRoundTripsThroughZlib) {
  RgbImage image(7, 5, 10, 20, 30);
  image.rgb[3 * 8] = 200;  // one distinct pixel
  const std::string path = ::testing::TempDir() + "render_test.png";
  WritePng(path, image);
  std::ifstream in(path, std::ios::binary);
  const std::vector<unsigned char> png((std::istreambuf_iterator<char>(in)), {});
  ASSERT_GT(png.size(), 33u);
  EXPECT_EQ(png[1], 'P');
  EXPECT_EQ(png[2], 'N');
  EXPECT_EQ(png[3], 'G');
  EXPECT_EQ(png[19], 7);  // IHDR width (big-endian, low byte)
  EXPECT_EQ(png[23], 5);  // height
  // IDAT follows IHDR (8 signature + 25 IHDR chunk bytes).
  const size_t idat = 33;
  const uint32_t length =
      (png[idat] << 24) | (png[idat + 1] << 16) | (png[idat + 2] << 8) | png[idat + 3];
  std::vector<unsigned char> raw(5 * (7 * 3 + 1));
  uLongf raw_size = raw.size();
  ASSERT_EQ(uncompress(raw.data(), &raw_size, &png[idat + 8], length), Z_OK);
  ASSERT_EQ(raw_size, raw.size());
  EXPECT_EQ(raw[1 * (7 * 3 + 1) + 1 + 3], 200);  // row 1, pixel 1, red: image.rgb[3 * 8]
  std::remove(path.c_str());
}

}  // namespace
}  // namespace im3hrl::sim::tools
