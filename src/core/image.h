// An 8-bit image held in memory (a mesh's texture, a rendered frame).
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace facerig {

/// Row-major, top row first, `channels` interleaved bytes per pixel (1..4).
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<std::uint8_t> pixels;  // width * height * channels

  bool empty() const { return width == 0 || height == 0; }
  std::uint8_t* at(int x, int y) { return pixels.data() + (std::size_t(y) * width + x) * channels; }
  const std::uint8_t* at(int x, int y) const {
    return pixels.data() + (std::size_t(y) * width + x) * channels;
  }
};

/// Reads PNG, JPEG, BMP or TGA (stb_image). Throws facerig::Error naming the file.
Image read_image(const std::filesystem::path& path);

/// Decodes an encoded image held in memory; `source` names it in errors.
Image decode_image(const std::uint8_t* data, std::size_t size, const std::string& source);

/// Encodes as PNG.
std::vector<std::uint8_t> encode_png(const Image& image);

/// Writes a PNG (or JPEG when the extension is .jpg/.jpeg) atomically.
void write_image(const std::filesystem::path& path, const Image& image);

}  // namespace facerig
