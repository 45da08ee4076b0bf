// Drawing on images for figure sheets: blank canvases, pasting, rectangles, text
// (stb_truetype with DejaVu Sans), and a perceptual colour map for heat maps.
#pragma once
#include <Eigen/Core>
#include <array>
#include <string>

#include "core/image.h"

namespace facerig::render {

using Rgb = std::array<std::uint8_t, 3>;

/// A width by height RGB image filled with `colour`.
Image blank_image(int width, int height, Rgb colour = {255, 255, 255});

/// Copies `src` into `dst` with its top-left corner at (x, y), clipped to dst.
void paste(Image& dst, const Image& src, int x, int y);

/// Fills the rectangle [x, x+w) by [y, y+h), clipped.
void fill_rect(Image& dst, int x, int y, int w, int h, Rgb colour);

/// Draws UTF-8 `text` with the left end of its baseline at (x, y), `pixel_height` tall,
/// anti-aliased over what is there. The font is DejaVu Sans (Debian fonts-dejavu-core) or the
/// TrueType file $FACERIG_FONT; throws facerig::Error naming the path when neither reads.
void draw_text(Image& dst, int x, int y, const std::string& text, float pixel_height, Rgb colour = {0, 0, 0});

/// Width in pixels draw_text would use.
int text_width(const std::string& text, float pixel_height);

/// Viridis (dark blue, green, yellow) at t in [0, 1], clamped: perceptually even, readable
/// in grey and by colour-blind readers. Components in [0, 1].
Eigen::Vector3d colormap(double t);

}  // namespace facerig::render
