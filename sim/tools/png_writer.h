// sim/tools/png_writer.h — writes an 8-bit RGB image as PNG (zlib from Debian's zlib1g-dev).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace im3hrl::sim::tools {

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // row-major, 3 bytes per pixel, top row first

  RgbImage() = default;
  RgbImage(int w, int h, uint8_t r = 255, uint8_t g = 255, uint8_t b = 255);
  // Copies `tile` with its top-left corner at (x, y); the tile must fit.
  void Paste(const RgbImage& tile, int x, int y);
};

// Throws engine::InputError if the file cannot be written.
void WritePng(const std::string& path, const RgbImage& image);

}  // namespace im3hrl::sim::tools
