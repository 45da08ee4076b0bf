// Offscreen rendering: a face that fills the frame's centre, every view, framing, and clear
// errors for bad sizes and views.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "io/mesh_io.h"
#include "render/canvas.h"
#include "render/renderer.h"
#include "rig/build.h"
#include "rig/mouth_interior.h"
#include "rig/rig.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;

namespace {
// Fraction of pixels that differ from the white background.
double covered(const Image& im) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < im.pixels.size(); i += 3)
    if (im.pixels[i] < 245 || im.pixels[i + 1] < 245 || im.pixels[i + 2] < 245) ++n;
  return double(n) / double(im.width * im.height);
}
bool is_background(const Image& im, int x, int y) {
  const auto* p = im.at(x, y);
  return p[0] >= 245 && p[1] >= 245 && p[2] >= 245;
}
}  // namespace

TEST(Render, TexturedFaceCoversTheCentreInEveryView) {
  render::Renderer r(320, 240);
  SCOPED_TRACE(r.device());
  r.set_mesh(test::sample_rig().neutral);
  const auto box = bounds(test::sample_rig().neutral.V);
  Image front;
  for (auto view : {render::View::front, render::View::left, render::View::right, render::View::three_quarter}) {
    const Image im = r.draw(render::frame_camera(box, view, 320.0 / 240.0));
    ASSERT_EQ(im.width, 320);
    ASSERT_EQ(im.height, 240);
    EXPECT_FALSE(is_background(im, 160, 120)) << int(view);
    EXPECT_GT(covered(im), view == render::View::front ? 0.2 : 0.08) << int(view);
    // Framed: the corners stay background.
    EXPECT_TRUE(is_background(im, 0, 0));
    EXPECT_TRUE(is_background(im, 319, 239));
    if (view == render::View::front) front = im;
  }
  // The texture shows: the front image has many distinct colours, not one flat grey.
  std::set<int> colours;
  for (std::size_t i = 0; i < front.pixels.size(); i += 3)
    colours.insert(front.pixels[i] / 8 * 1024 + front.pixels[i + 1] / 8 * 32 + front.pixels[i + 2] / 8);
  EXPECT_GT(colours.size(), 200u);
  write_image(test::scratch("render") / "front.png", front);
}

TEST(Render, PositionsChangeThePictureAndColoursReplaceTheTexture) {
  const rig::Rig& rig = test::sample_rig();
  render::Renderer r(200, 200);
  r.set_mesh(rig.neutral);
  const auto cam = render::frame_camera(bounds(rig.neutral.V), render::View::front, 1.0);
  const Image a = r.draw(cam);
  const Image b = r.draw(cam, rig.neutral.V + rig.find("surprise")->D);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) differ += a.pixels[i] != b.pixels[i];
  EXPECT_GT(differ, a.pixels.size() / 50);
  render::DrawOptions red;
  red.colours = Eigen::MatrixXd::Zero(rig.neutral.V.rows(), 3);
  red.colours.col(0).setOnes();
  const Image c = r.draw(cam, {}, red);
  const auto* p = c.at(100, 100);
  EXPECT_GT(p[0], 3 * std::max<int>(1, std::max(p[1], p[2])));
}

TEST(Render, AnOpenMouthShowsADarkInteriorNotTheBackground) {
  const rig::Rig& rig = test::sample_rig();
  render::Renderer r(300, 300);
  r.set_mesh(rig.neutral);
  const Eigen::MatrixXd V = rig.neutral.V + rig.find("surprise")->D;  // the jaw drops
  const auto cam = render::frame_camera(bounds(V), render::View::front, 1.0);
  const Image im = r.draw(cam, V);
  // The middle of the opening: between the inner lip centres (landmarks 16 and 20).
  const Eigen::Vector3d mid = (V.row(16) + V.row(20)).transpose() / 2;
  ASSERT_GT((V.row(16) - V.row(20)).norm(), 4.0) << "the sample's surprise opens the mouth (mm)";
  const Eigen::Vector4f clip = cam.projection * cam.view * Eigen::Vector4f(float(mid.x()), float(mid.y()), float(mid.z()), 1);
  const int x = int((clip.x() / clip.w() + 1) / 2 * 300), y = int((1 - clip.y() / clip.w()) / 2 * 300);
  const auto* p = im.at(x, y);
  EXPECT_FALSE(is_background(im, x, y));
  EXPECT_LT(std::max({int(p[0]), int(p[1]), int(p[2])}), 90) << int(p[0]) << " " << int(p[1]) << " " << int(p[2]);
  EXPECT_GE(p[0], p[2]);  // dark red-brown
  // A mesh that is not a face in template topology has none.
  EXPECT_FALSE(rig::has_mouth_opening(test::grid_mesh()));
  EXPECT_TRUE(rig::has_mouth_opening(rig.neutral));
}

TEST(Render, BadSizesAndViewsAreClearErrors) {
  EXPECT_NE(error_of([] { render::Renderer r(0, 10); }).find("1 to 8192"), std::string::npos);
  EXPECT_NE(error_of([] { render::parse_size("640x0"); }).find("1 to 8192"), std::string::npos);
  EXPECT_NE(error_of([] { render::parse_size("big"); }).find("WIDTHxHEIGHT"), std::string::npos);
  EXPECT_EQ(render::parse_size("640x480"), std::make_pair(640, 480));
  const auto e = error_of([] { render::parse_view("top"); });
  EXPECT_NE(e.find("top"), std::string::npos);
  EXPECT_NE(e.find("three-quarter"), std::string::npos);
}

TEST(Render, TextIsDrawnAndMeasured) {
  Image im = render::blank_image(200, 40);
  render::draw_text(im, 5, 30, "joy 100 %", 24);
  EXPECT_GT(render::text_width("joy 100 %", 24), 60);
  EXPECT_LT(render::text_width("joy 100 %", 24), 190);
  double dark = 0;
  for (std::size_t i = 0; i < im.pixels.size(); i += 3) dark += im.pixels[i] < 128;
  EXPECT_GT(dark, 100);
  EXPECT_NEAR(render::colormap(0).x(), 0.267, 1e-9);
  EXPECT_NEAR(render::colormap(1).z(), 0.144, 1e-9);
}
