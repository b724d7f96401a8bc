#include "sim/tools/png_writer.h"

#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "engine/core/check.h"

namespace im3hrl::sim::tools {
namespace {

void PutU32(std::vector<uint8_t>& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<uint8_t>(v >> shift));
}

void Chunk(std::vector<uint8_t>& out, const char type[4], const std::vector<uint8_t>& data) {
  PutU32(out, static_cast<uint32_t>(data.size()));
  const size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  PutU32(out, static_cast<uint32_t>(crc32(0, out.data() + start, out.size() - start)));
}

}  // namespace

RgbImage::RgbImage(int w, int h, uint8_t r, uint8_t g, uint8_t b) : width(w), height(h) {
  rgb.resize(static_cast<size_t>(w) * h * 3);
  for (size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = r;
    rgb[i + 1] = g;
    rgb[i + 2] = b;
  }
}

void RgbImage::Paste(const RgbImage& tile, int x, int y) {
  IM3HRL_DEMAND(x >= 0 && y >= 0 && x + tile.width <= width && y + tile.height <= height,
                "tile " << tile.width << "x" << tile.height << " at " << x << "," << y
                        << " outside " << width << "x" << height);
  for (int row = 0; row < tile.height; ++row) {
    std::memcpy(&rgb[(static_cast<size_t>(y + row) * width + x) * 3],
                &tile.rgb[static_cast<size_t>(row) * tile.width * 3], tile.width * 3);
  }
}

void WritePng(const std::string& path, const RgbImage& image) {
  // Scanlines with filter type 0 (none); zlib does the rest.
  std::vector<uint8_t> raw;
  raw.reserve(static_cast<size_t>(image.height) * (image.width * 3 + 1));
  for (int row = 0; row < image.height; ++row) {
    raw.push_back(0);
    const uint8_t* line = &image.rgb[static_cast<size_t>(row) * image.width * 3];
    raw.insert(raw.end(), line, line + image.width * 3);
  }
  uLongf compressed_size = compressBound(raw.size());
  std::vector<uint8_t> compressed(compressed_size);
  IM3HRL_DEMAND(compress2(compressed.data(), &compressed_size, raw.data(), raw.size(), 9) == Z_OK,
                "zlib compress2 failed");
  compressed.resize(compressed_size);

  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<uint8_t> header;
  PutU32(header, image.width);
  PutU32(header, image.height);
  header.insert(header.end(), {8, 2, 0, 0, 0});  // 8-bit, RGB, deflate, no filter, no interlace
  Chunk(png, "IHDR", header);
  Chunk(png, "IDAT", compressed);
  Chunk(png, "IEND", {});

  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    throw engine::InputError("cannot write \"" + path + "\": " + std::strerror(errno));
  }
  const bool ok = std::fwrite(png.data(), 1, png.size(), f) == png.size();
  if (std::fclose(f) != 0 || !ok) throw engine::InputError("failed writing \"" + path + "\"");
}

}  // namespace im3hrl::sim::tools
