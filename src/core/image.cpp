#include "core/image.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <cstring>

#include "core/error.h"
#include "core/files.h"

namespace facerig {
namespace fs = std::filesystem;

Image decode_image(const std::uint8_t* data, std::size_t size, const std::string& source) {
  if (size == 0) throw Error(source + ": empty image");
  if (size > std::size_t(INT32_MAX)) throw Error(source + ": image too large");
  int w = 0, h = 0, n = 0;
  // Sizes first: a few header bytes can claim a 32000 x 32000 image (GBs and a minute).
  constexpr int max_side = 16384;  // the largest texture GPUs take
  if (stbi_info_from_memory(data, static_cast<int>(size), &w, &h, &n) && (w > max_side || h > max_side))
    throw Error(source + ": image of " + std::to_string(w) + " x " + std::to_string(h) + " pixels, more than " +
                std::to_string(max_side) + " a side");
  stbi_uc* pixels = stbi_load_from_memory(data, static_cast<int>(size), &w, &h, &n, 0);
  if (!pixels) throw Error(source + ": cannot decode image (" + stbi_failure_reason() + ")");
  Image image;
  image.width = w;
  image.height = h;
  image.channels = n;
  image.pixels.assign(pixels, pixels + std::size_t(w) * h * n);
  stbi_image_free(pixels);
  return image;
}

Image read_image(const fs::path& path) {
  const std::string bytes = read_file(path);
  return decode_image(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(),
                      path.string());
}

namespace {
void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}
void check_image(const Image& image) {
  if (image.empty() || image.channels < 1 || image.channels > 4 ||
      image.pixels.size() != std::size_t(image.width) * image.height * image.channels)
    throw Error("cannot encode an empty or inconsistent image");
}
}  // namespace

std::vector<std::uint8_t> encode_png(const Image& image) {
  check_image(image);
  std::vector<std::uint8_t> out;
  if (!stbi_write_png_to_func(append_bytes, &out, image.width, image.height, image.channels,
                              image.pixels.data(), image.width * image.channels))
    throw Error("PNG encoding failed");
  return out;
}

void write_image(const fs::path& path, const Image& image) {
  check_image(image);
  const std::string ext = extension_of(path);
  std::vector<std::uint8_t> bytes;
  if (ext == ".jpg" || ext == ".jpeg") {
    if (!stbi_write_jpg_to_func(append_bytes, &bytes, image.width, image.height, image.channels,
                                image.pixels.data(), 92))
      throw file_error(path, "JPEG encoding failed");
  } else if (ext == ".png") {
    bytes = encode_png(image);
  } else {
    throw file_error(path, "unsupported image type (use .png or .jpg)");
  }
  write_file_atomically(path,
                        std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace facerig
