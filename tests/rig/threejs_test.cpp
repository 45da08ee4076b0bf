// A real consumer reads the rig: three.js's GLTFLoader (under node, textures left out) finds
// one morph target per shape by name, at the same vertex positions, and the animation clip.
#include <gtest/gtest.h>

#include <cstdlib>

#include "core/files.h"
#include "rig/animate.h"
#include "rig/build.h"
#include "rig/rig.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;

TEST(RigThreeJs, GltfLoaderFindsTheMorphTargetsByNameAndTheAnimation) {
  const fs::path js = fs::path(FACERIG_SOURCE_DIR) / "tools/js";
  if (!fs::exists(js / "node_modules/three") || std::system("node --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "skipped: node or tools/js/node_modules/three missing (run tools/setup.sh)";
  const rig::Rig& r = test::sample_rig();
  const fs::path dir = test::scratch("rig_threejs");
  rig::write_rig(dir / "rig.glb", r);
  const auto anim = test::run_cli("animate '" + (dir / "rig.glb").string() +
                                  "' --keys '0:neutral; 1:joy=1; 2:joy=1,surprise=0.3; 3:neutral' -o '" +
                                  (dir / "anim.glb").string() + "'");
  ASSERT_EQ(anim.exit_code, 0) << anim.output;
  auto inspect = [&](const std::string& name) {
    const auto run = test::run_cli_command("node '" + (js / "inspect-gltf-three.mjs").string() + "' '" +
                                           (dir / (name + ".glb")).string() + "' '" + (dir / (name + ".json")).string() + "'");
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return nlohmann::json::parse(read_file(dir / (name + ".json")));
  };
  const auto j = inspect("rig");
  ASSERT_EQ(j.size(), 1u);
  const auto& mesh = j.begin().value();
  EXPECT_EQ(mesh["vertices"], 9648);
  EXPECT_TRUE(mesh["textured"].get<bool>());
  std::vector<std::string> names;
  for (const auto& s : r.shapes) names.push_back(s.name);
  EXPECT_EQ(mesh["targets"].get<std::vector<std::string>>(), names);
  // three.js keeps glTF's frame (y up) and metres.
  auto check = [&](const std::string& key, const Eigen::MatrixXd& expect_mm) {
    const auto& co = mesh["shape_keys"][key];
    ASSERT_EQ(co.size(), std::size_t(3 * expect_mm.rows())) << key;
    double worst = 0;
    for (Eigen::Index i = 0; i < expect_mm.rows(); ++i)
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(co[std::size_t(3 * i + c)].get<double>() - expect_mm(i, c) * 1e-3));
    EXPECT_LT(worst, 1e-6) << key;  // float32 rounding only
  };
  check("Basis", r.neutral.V);
  for (const auto& s : r.shapes) check(s.name, r.neutral.V + s.D);

  const auto a = inspect("anim").begin().value();
  ASSERT_EQ(a["animations"].size(), 1u);
  EXPECT_NEAR(a["animations"][0]["duration"].get<double>(), 3.0, 1e-6);
  const auto& track = a["animations"][0]["tracks"][0];
  EXPECT_NE(track["name"].get<std::string>().find("morphTargetInfluences"), std::string::npos) << track.dump();
  EXPECT_EQ(track["keys"], 91);  // 3 s at 30 fps, both ends
}
