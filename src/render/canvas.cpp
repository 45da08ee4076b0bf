#include "render/canvas.h"

#include <stb/stb_truetype.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <vector>

#include "core/error.h"
#include "core/files.h"

namespace facerig::render {

Image blank_image(int width, int height, Rgb colour) {
  Image im;
  im.width = width;
  im.height = height;
  im.channels = 3;
  im.pixels.resize(std::size_t(width) * std::size_t(height) * 3);
  for (std::size_t i = 0; i < im.pixels.size(); i += 3)
    for (int c = 0; c < 3; ++c) im.pixels[i + std::size_t(c)] = colour[std::size_t(c)];
  return im;
}

void paste(Image& dst, const Image& src, int x, int y) {
  for (int sy = 0; sy < src.height; ++sy) {
    const int dy = y + sy;
    if (dy < 0 || dy >= dst.height) continue;
    for (int sx = 0; sx < src.width; ++sx) {
      const int dx = x + sx;
      if (dx < 0 || dx >= dst.width) continue;
      const std::uint8_t* p = src.at(sx, sy);
      std::uint8_t* q = dst.at(dx, dy);
      for (int c = 0; c < dst.channels; ++c) q[c] = p[std::min(c, src.channels - 1)];
    }
  }
}

void fill_rect(Image& dst, int x, int y, int w, int h, Rgb colour) {
  for (int yy = std::max(0, y); yy < std::min(dst.height, y + h); ++yy)
    for (int xx = std::max(0, x); xx < std::min(dst.width, x + w); ++xx)
      for (int c = 0; c < std::min(3, dst.channels); ++c) dst.at(xx, yy)[c] = colour[std::size_t(c)];
}

namespace {

struct Font {
  std::string bytes;
  stbtt_fontinfo info{};
};

const Font& font() {
  static Font f;
  static std::once_flag once;
  std::call_once(once, [] {
    const char* env = std::getenv("FACERIG_FONT");
    const std::filesystem::path path = env && *env ? env : "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
    if (!std::filesystem::exists(path))
      throw Error(path.string() + ": font not found; install fonts-dejavu-core (tools/setup.sh does) or set FACERIG_FONT");
    f.bytes = read_file(path);
    const auto* data = reinterpret_cast<const unsigned char*>(f.bytes.data());
    if (!stbtt_InitFont(&f.info, data, stbtt_GetFontOffsetForIndex(data, 0)))
      throw Error(path.string() + ": not a TrueType font stb_truetype can read");
  });
  if (f.bytes.empty()) throw Error("font: an earlier attempt to load it failed");
  return f;
}

// UTF-8 to code points; bad bytes become U+FFFD.
std::vector<int> code_points(const std::string& s) {
  std::vector<int> out;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    int n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (n == 0 || i + std::size_t(n) > s.size()) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    int cp = n == 1 ? c : c & (0x7F >> n);
    for (int k = 1; k < n; ++k) cp = (cp << 6) | (static_cast<unsigned char>(s[i + std::size_t(k)]) & 0x3F);
    out.push_back(cp);
    i += std::size_t(n);
  }
  return out;
}

}  // namespace

int text_width(const std::string& text, float pixel_height) {
  const Font& f = font();
  const float scale = stbtt_ScaleForPixelHeight(&f.info, pixel_height);
  float x = 0;
  const auto cps = code_points(text);
  for (std::size_t i = 0; i < cps.size(); ++i) {
    int advance = 0, lsb = 0;
    stbtt_GetCodepointHMetrics(&f.info, cps[i], &advance, &lsb);
    x += float(advance) * scale;
    if (i + 1 < cps.size()) x += scale * float(stbtt_GetCodepointKernAdvance(&f.info, cps[i], cps[i + 1]));
  }
  return int(std::ceil(x));
}

void draw_text(Image& dst, int x, int y, const std::string& text, float pixel_height, Rgb colour) {
  const Font& f = font();
  const float scale = stbtt_ScaleForPixelHeight(&f.info, pixel_height);
  float pen = float(x);
  const auto cps = code_points(text);
  std::vector<unsigned char> glyph;
  for (std::size_t i = 0; i < cps.size(); ++i) {
    int x0, y0, x1, y1;
    const float shift = pen - std::floor(pen);
    stbtt_GetCodepointBitmapBoxSubpixel(&f.info, cps[i], scale, scale, shift, 0, &x0, &y0, &x1, &y1);
    const int w = x1 - x0, h = y1 - y0;
    if (w > 0 && h > 0) {
      glyph.assign(std::size_t(w) * std::size_t(h), 0);
      stbtt_MakeCodepointBitmapSubpixel(&f.info, glyph.data(), w, h, w, scale, scale, shift, 0, cps[i]);
      for (int gy = 0; gy < h; ++gy)
        for (int gx = 0; gx < w; ++gx) {
          const int px = int(std::floor(pen)) + x0 + gx, py = y + y0 + gy;
          if (px < 0 || py < 0 || px >= dst.width || py >= dst.height) continue;
          const float a = float(glyph[std::size_t(gy * w + gx)]) / 255.0f;
          std::uint8_t* q = dst.at(px, py);
          for (int c = 0; c < std::min(3, dst.channels); ++c)
            q[c] = std::uint8_t(std::lround(float(q[c]) * (1 - a) + float(colour[std::size_t(c)]) * a));
        }
    }
    int advance = 0, lsb = 0;
    stbtt_GetCodepointHMetrics(&f.info, cps[i], &advance, &lsb);
    pen += float(advance) * scale;
    if (i + 1 < cps.size()) pen += scale * float(stbtt_GetCodepointKernAdvance(&f.info, cps[i], cps[i + 1]));
  }
}

Eigen::Vector3d colormap(double t) {
  // Viridis (matplotlib's, CC0) at eleven evenly spaced stops, linearly interpolated.
  static const double stops[11][3] = {{0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530},
                                      {0.207, 0.372, 0.553}, {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551},
                                      {0.135, 0.659, 0.518}, {0.267, 0.749, 0.441}, {0.478, 0.821, 0.318},
                                      {0.741, 0.873, 0.150}, {0.993, 0.906, 0.144}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  const double s = t * 10;
  const int i = std::min(9, int(s));
  const double f = s - i;
  const double* a = stops[i];
  const double* b = stops[i + 1];
  return {a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])};
}

}  // namespace facerig::render
