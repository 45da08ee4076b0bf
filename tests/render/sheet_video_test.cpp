// Figure sheets have the grid they promise; videos have the frames and duration they
// promise (ffprobe); the render verb refuses bad input clearly.
#include <gtest/gtest.h>

#include <cstdlib>

#include "core/files.h"
#include "render/canvas.h"
#include "render/sheet.h"
#include "render/video.h"
#include "rig/animate.h"
#include "rig/build.h"
#include "rig/rig.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;

namespace {
bool is_background(const Image& im, int x, int y) {
  const auto* p = im.at(x, y);
  return p[0] >= 245 && p[1] >= 245 && p[2] >= 245;
}
// Non-background pixels in a rectangle.
int inked(const Image& im, int x0, int y0, int w, int h) {
  int n = 0;
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x) n += !is_background(im, x, y);
  return n;
}
bool have(const char* tool) { return std::system((std::string(tool) + " -version >/dev/null 2>&1").c_str()) == 0; }
}  // namespace

TEST(RenderSheet, ExpressionsSheetIsARowPerShapeAndAColumnPerStep) {
  render::SheetOptions o;
  o.cell_width = 100;
  o.cell_height = 120;
  o.shapes = {"joy", "surprise"};
  const Image s = render::figure_sheet(test::sample_rig(), render::SheetKind::expressions, o);
  // Two rows of 120 and five columns of 100, plus the labels around them.
  EXPECT_GT(s.width, 500);
  EXPECT_LT(s.width, 500 + 160);
  EXPECT_GT(s.height, 240);
  EXPECT_LT(s.height, 240 + 100);
  // Every cell has a face at its centre: the grid sits at the right and bottom edges.
  const int left = s.width - 500 - int(std::max(12.0f, 120 * 0.07f) * 0.6f);
  const int head = s.height - 240 - int(std::max(12.0f, 120 * 0.07f) * 0.6f);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 5; ++c)
      EXPECT_GT(inked(s, left + c * 100 + 30, head + r * 120 + 30, 40, 60), 1500) << r << "," << c;
  // Labels: the left margin holds the shape names.
  EXPECT_GT(inked(s, 0, head, left, 240), 50);
  write_image(test::scratch("render_sheet") / "expressions.png", s);
}

TEST(RenderSheet, HeatmapAndVectorSheetsHaveACellPerShape) {
  const rig::Rig& r = test::sample_rig();
  render::SheetOptions o;
  o.cell_width = 120;
  o.cell_height = 140;
  for (auto kind : {render::SheetKind::heatmap, render::SheetKind::vectors, render::SheetKind::shapes}) {
    const Image s = render::figure_sheet(r, kind, o);
    // Six shapes: three columns, two rows.
    EXPECT_GE(s.width, 3 * 120);
    EXPECT_LT(s.width, 3 * 120 + 60);
    EXPECT_GE(s.height, 2 * 140);
    write_image(test::scratch("render_sheet") / ("sheet" + std::to_string(int(kind)) + ".png"), s);
  }
  EXPECT_NE(error_of([&] {
              render::SheetOptions bad;
              bad.shapes = {"smile"};
              render::figure_sheet(r, render::SheetKind::heatmap, bad);
            }).find("smile"),
            std::string::npos);
  rig::Rig bare;
  bare.neutral = r.neutral;
  EXPECT_NE(error_of([&] { render::figure_sheet(bare, render::SheetKind::vectors); }).find("no shapes"), std::string::npos);
  EXPECT_NE(error_of([] { render::parse_sheet("figure4"); }).find("expressions, heatmap, vectors or shapes"), std::string::npos);
}

TEST(RenderVideo, FramesAndDurationMatchTheAnimationAndTheSound) {
  if (!have("ffmpeg") || !have("ffprobe")) GTEST_SKIP() << "skipped: ffmpeg/ffprobe not installed (tools/setup.sh installs them)";
  const fs::path dir = test::scratch("render_video");
  const rig::Rig& r = test::sample_rig();
  const auto anim = rig::animate(r, rig::parse_keys("0:neutral; 1:joy=1; 2:neutral"), 30, rig::Curve::linear);
  render::VideoOptions o;
  o.width = 161;  // odd: rounded up to 162
  o.height = 120;
  o.fps = 25;
  auto res = render::write_video(dir / "a.mp4", r, anim, o);
  EXPECT_EQ(res.frames, 50);
  EXPECT_DOUBLE_EQ(res.seconds, 2.0);
  const auto probe = [&](const std::string& file, const std::string& what) {
    return test::run_cli_command("ffprobe -v error -show_entries " + what + " -of default=nw=1:nk=1 '" +
                                 (dir / file).string() + "'")
        .output;
  };
  EXPECT_EQ(std::stoi(probe("a.mp4", "stream=nb_frames")), 50);
  EXPECT_NEAR(std::stod(probe("a.mp4", "format=duration")), 2.0, 0.05);
  EXPECT_EQ(probe("a.mp4", "stream=width"), "162\n");
  // With a 3 s sound the video lasts 3 s (the last pose holds) and carries AAC.
  ASSERT_EQ(test::run_cli_command("ffmpeg -loglevel error -y -f lavfi -i sine=frequency=300:duration=3 '" +
                                  (dir / "tone.wav").string() + "'")
                .exit_code,
            0);
  EXPECT_NEAR(render::wav_seconds(dir / "tone.wav"), 3.0, 1e-3);
  o.audio = dir / "tone.wav";
  res = render::write_video(dir / "b.mp4", r, anim, o);
  EXPECT_EQ(res.frames, 75);
  EXPECT_NE(probe("b.mp4", "stream=codec_name").find("aac"), std::string::npos);
  EXPECT_NEAR(std::stod(probe("b.mp4", "format=duration")), 3.0, 0.1);
  // Bad sound: a clear error naming it, and no video left behind.
  write_file_atomically(dir / "noise.wav", "not a wav");
  o.audio = dir / "noise.wav";
  EXPECT_NE(error_of([&] { render::write_video(dir / "c.mp4", r, anim, o); }).find("noise.wav"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "c.mp4"));
}

TEST(RenderCli, PicturesSheetsAndErrors) {
  const fs::path dir = test::scratch("render_cli");
  rig::write_rig(dir / "rig.glb", test::sample_rig());
  const std::string rig = std::string("'").append((dir / "rig.glb").string()).append("'");  // GCC 12: no -Wrestrict
  auto r = test::run_cli("render " + rig + " --weights joy=1 --view three-quarter --size 200x150 -o '" +
                         (dir / "joy.png").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Image im = read_image(dir / "joy.png");
  EXPECT_EQ(im.width, 200);
  EXPECT_EQ(im.height, 150);
  EXPECT_FALSE(is_background(im, 100, 75));
  r = test::run_cli("render " + rig + " --sheet heatmap --size 100x120 -o '" + (dir / "heat.png").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "heat.png"));
  // Bad input: unknown view, zero size, missing rig, unknown shape, a rig without animation.
  const std::pair<std::string, std::string> bad[] = {
      {"render " + rig + " --view top -o '" + (dir / "x.png").string() + "'", "three-quarter"},
      {"render " + rig + " --size 0x100 -o '" + (dir / "x.png").string() + "'", "1 to 8192"},
      {"render '" + (dir / "missing.glb").string() + "' -o '" + (dir / "x.png").string() + "'", "missing.glb"},
      {"render " + rig + " --weights smile=1 -o '" + (dir / "x.png").string() + "'", "smile"},
      {"render " + rig + " --video '" + (dir / "x.mp4").string() + "'", "no animation"},
  };
  for (const auto& [args, says] : bad) {
    const auto e = test::run_cli(args);
    EXPECT_NE(e.exit_code, 0) << args;
    EXPECT_NE(e.output.find(says), std::string::npos) << args << "\n" << e.output;
  }
  EXPECT_FALSE(fs::exists(dir / "x.png"));
  EXPECT_FALSE(fs::exists(dir / "x.mp4"));
}
