// Every kind of GLB facerig writes passes the Khronos glTF validator with 0 errors.
#include <gtest/gtest.h>

#include <cstdlib>

#include "io/mesh_io.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;

TEST(GltfValidator, FacerigGlbsHaveNoErrors) {
  const fs::path validator = fs::path(FACERIG_SOURCE_DIR) / "tools/js/validate-gltf.js";
  if (!fs::exists(fs::path(FACERIG_SOURCE_DIR) / "tools/js/node_modules/gltf-validator") ||
      std::system("node --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "skipped: node or tools/js/node_modules/gltf-validator missing (run tools/setup.sh)";
  const fs::path dir = test::scratch("gltf_validator");
  Mesh m = test::grid_mesh(8);
  io::write_mesh(dir / "textured-morph.glb", m);
  // Seams split, no colours, no texture, no targets.
  Mesh seams = m;
  seams.TC.resize(seams.F.rows() * 3, 2);
  seams.FTC.resize(seams.F.rows(), 3);
  for (Eigen::Index f = 0; f < seams.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      seams.FTC(f, c) = int(3 * f + c);
      seams.TC.row(3 * f + c) << double(f % 7) / 7.0, c / 3.0;
    }
  seams.VC.resize(0, 3);
  seams.texture = {};
  seams.targets.clear();
  io::write_mesh(dir / "seams.glb", seams);
  Mesh bare;
  bare.V = m.V;
  bare.F = m.F;
  io::write_mesh(dir / "bare.glb", bare);
  // The corresponded sample neutral: the real thing.
  const auto r = test::run_cli("correspond '" + (test::sample_subject() / "neutral.ply").string() + "' --landmarks '" +
                               (test::sample_subject() / "neutral.landmarks.json").string() + "' -o '" +
                               (dir / "neutral.glb").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string cmd = "node '" + validator.string() + "'";
  for (const char* f : {"textured-morph.glb", "seams.glb", "bare.glb", "neutral.glb"}) cmd += " '" + (dir / f).string() + "'";
  const auto out = test::run_cli_command(cmd);
  EXPECT_EQ(out.exit_code, 0) << out.output;
  EXPECT_EQ(out.output.find("\"errors\":1"), std::string::npos) << out.output;
}
