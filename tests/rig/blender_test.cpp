// A real consumer reads the rig: Blender imports it with one shape key per shape, at the
// same vertex positions.
#include <gtest/gtest.h>

#include <cstdlib>

#include "core/files.h"
#include "rig/build.h"
#include "rig/rig.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;

TEST(RigBlender, ImportsOneShapeKeyPerShapeAtTheSamePositions) {
  if (std::system("blender --version >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "skipped: blender not installed (tools/setup.sh installs it)";
  const rig::Rig& r = test::sample_rig();
  const fs::path dir = test::scratch("rig_blender");
  rig::write_rig(dir / "rig.glb", r);
  const auto run = test::run_cli_command("blender -b --factory-startup --python '" +
                                         (fs::path(FACERIG_SOURCE_DIR) / "tools/blender/inspect_gltf.py").string() +
                                         "' -- '" + (dir / "rig.glb").string() + "' '" + (dir / "keys.json").string() + "'");
  ASSERT_TRUE(fs::exists(dir / "keys.json")) << run.output.substr(run.output.size() > 3000 ? run.output.size() - 3000 : 0);
  const auto j = nlohmann::json::parse(read_file(dir / "keys.json"));
  ASSERT_EQ(j.size(), 1u);
  const auto& mesh = j.begin().value();
  EXPECT_EQ(mesh["vertices"], 9648);
  const auto& keys = mesh["shape_keys"];
  ASSERT_EQ(keys.size(), r.shapes.size() + 1);  // Basis + one per shape
  // Blender is Z-up: (x, y, z) in glTF is (x, -z, y) there; the file is in metres.
  auto check = [&](const std::string& key, const Eigen::MatrixXd& expect_mm) {
    const auto& co = keys[key];
    ASSERT_EQ(co.size(), std::size_t(3 * expect_mm.rows())) << key;
    double worst = 0;
    for (Eigen::Index i = 0; i < expect_mm.rows(); ++i) {
      const Eigen::Vector3d g = expect_mm.row(i).transpose() * 1e-3;
      const Eigen::Vector3d b(co[std::size_t(3 * i)].get<double>(), co[std::size_t(3 * i + 1)].get<double>(),
                              co[std::size_t(3 * i + 2)].get<double>());
      worst = std::max(worst, (Eigen::Vector3d(g.x(), -g.z(), g.y()) - b).norm());
    }
    EXPECT_LT(worst, 1e-6) << key;  // metres: float32 rounding only
  };
  check("Basis", r.neutral.V);
  for (const auto& s : r.shapes) check(s.name, r.neutral.V + s.D);
}
