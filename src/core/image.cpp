#include "core/image.h"

#include <png.h>
#include <stb_image.h>
#include <stb_image_write.h>

#include <csetjmp>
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

// libpng's writer with its bytes appended to a vector. libpng reports errors by longjmp to
// the setjmp here, so this frame holds no object with a destructor; the caller's vector takes
// the bytes. Returns false on an error.
void png_append(png_structp png, png_bytep data, png_size_t size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + size);
}
void png_no_flush(png_structp) {}

bool write_png_rows(png_structp png, png_infop info, const Image& image, std::vector<std::uint8_t>* out) {
  if (setjmp(png_jmpbuf(png))) return false;
  static const int color_type[] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGBA};
  png_set_write_fn(png, out, png_append, png_no_flush);
  png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), 8, color_type[image.channels],
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // zlib's fastest level with the Sub filter: on a 640 x 480 scan texture 9.9 ms and 513 kB,
  // against stb_image_write's 54 ms and 699 kB; libpng's filter choice per row costs twice the
  // time for 5 % less (18 ms, 489 kB), level 6 nine times (90 ms, 448 kB).
  png_set_compression_level(png, 1);
  png_set_filter(png, 0, PNG_FILTER_SUB);
  png_write_info(png, info);
  const std::size_t stride = std::size_t(image.width) * std::size_t(image.channels);
  for (int y = 0; y < image.height; ++y) png_write_row(png, image.pixels.data() + std::size_t(y) * stride);
  png_write_end(png, nullptr);
  return true;
}
}  // namespace

std::vector<std::uint8_t> encode_png(const Image& image) {
  check_image(image);
  std::vector<std::uint8_t> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  const bool ok = png && info && write_png_rows(png, info, image, &out);
  png_destroy_write_struct(png ? &png : nullptr, info ? &info : nullptr);
  if (!ok) throw Error("PNG encoding failed");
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
