// `facerig demo` runs the whole pipeline on built-in data and leaves files that re-load.
#include <gtest/gtest.h>

#include <cstdlib>

#include "core/image.h"
#include "io/gltf.h"
#include "rig/rig.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;

TEST(Demo, RunsEveryStageAndItsFilesReload) {
  const fs::path dir = test::scratch("demo");
  const auto r = test::run_cli("demo --quiet -o '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("done: outputs in"), std::string::npos);
  const rig::Rig rig = rig::read_rig(dir / "rig.glb");
  EXPECT_EQ(rig.neutral.V.rows(), 9648);
  EXPECT_EQ(rig.shapes.size(), 6u);
  const auto anim = io::read_gltf_animation(dir / "animation.glb");
  ASSERT_TRUE(anim.has_value());
  EXPECT_EQ(anim->times.size(), 121u);
  EXPECT_EQ(anim->weights.cols(), 6);
  for (const char* png : {"sheet-expressions.png", "sheet-heatmap.png", "sheet-vectors.png", "posed-joy-0.6-surprise-0.3.png"}) {
    const Image im = read_image(dir / png);
    std::size_t inked = 0;
    for (std::size_t i = 0; i < im.pixels.size(); ++i) inked += im.pixels[i] < 200;
    EXPECT_GT(inked, im.pixels.size() / 20) << png;  // not blank
  }
  // The face speaks: sound, timeline and animation (and the video where ffmpeg is).
  EXPECT_GT(fs::file_size(dir / "speech.wav"), 20000u);
  EXPECT_TRUE(fs::exists(dir / "speech.visemes.json"));
  EXPECT_TRUE(io::read_gltf_animation(dir / "speech.glb").has_value());
  if (std::system("ffmpeg -version >/dev/null 2>&1") == 0) {
    EXPECT_GT(fs::file_size(dir / "animation.mp4"), 10000u);
    EXPECT_GT(fs::file_size(dir / "speech.mp4"), 10000u);
  }
}
