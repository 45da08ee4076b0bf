// A rig of a real person: the Spacetime Faces meshes (one topology, landmarks as vertex ids
// placed once on the neutral), built, posed, and each shape compared with the displacement the
// registered data itself gives for the same point of the face.
#include <gtest/gtest.h>

#include "core/stats.h"
#include "geometry/mesh_query.h"
#include "io/mesh_io.h"
#include "rig/build.h"
#include "rig/rig.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;

TEST(RigShared, SpacetimeFacesRigMatchesTheRegisteredDisplacements) {
  FACERIG_REQUIRE_SHARED("expressions/spacetime-faces");
  const fs::path dir = test::scratch("rig_spacetime");
  const auto made = test::run_cli_command("FACERIG='" + std::string(FACERIG_CLI) + "' '" + FACERIG_SOURCE_DIR +
                                          "/tools/spacetime-subject.sh' '" + (dir / "subject").string() + "'");
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const io::Subject s = io::read_subject(dir / "subject");
  const rig::BuildResult b = rig::build_rig(s);
  const rig::Rig& r = b.rig;
  ASSERT_EQ(r.neutral.V.rows(), 9648);
  ASSERT_EQ(r.shapes.size(), 3u);
  const Mesh neutral = io::read_mesh(dir / "subject/neutral.ply");
  const geometry::MeshQuery on_neutral(neutral.V, neutral.F);
  for (const auto& shape : r.shapes) {
    SCOPED_TRACE(shape.name);
    const Mesh expr = io::read_mesh(dir / "subject" / s.find(shape.name)->mesh.filename());
    const auto& m = b.report["captures"][shape.name]["motion_removed"];
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    for (int i = 0; i < 3; ++i) {
      t[i] = m["translation"][i].get<double>();
      for (int k = 0; k < 3; ++k) R(i, k) = m["rotation"][i][k].get<double>();
    }
    std::vector<double> err, size;
    for (Eigen::Index i = 0; i < r.neutral.V.rows(); ++i) {
      const auto p = on_neutral.closest_point(r.neutral.V.row(i).transpose(), 1.0);
      if (!p) continue;
      Eigen::Vector3d y = Eigen::Vector3d::Zero();
      for (int c = 0; c < 3; ++c) y += p->bary[c] * expr.V.row(neutral.F(p->face, c)).transpose();
      const Eigen::Vector3d data = R.transpose() * (y - t) - p->point;  // home, minus the neutral point
      err.push_back((shape.D.row(i).transpose() - data).norm());
      size.push_back(data.norm());
    }
    ASSERT_GT(err.size(), 9000u);  // nearly every rig vertex lies on the neutral
    const auto e = summarize(err), d = summarize(size);
    // A registered set: only the neutral is corresponded and every shape takes the same
    // points of its own mesh, so the rig reproduces the data (0.002 mm mean measured; it
    // was 0.85-1.51 mm when every capture was corresponded on its own).
    EXPECT_LT(e.mean, 0.05);
    EXPECT_LT(e.p95, 0.05);
    EXPECT_TRUE(b.report["registered"].get<bool>());
    EXPECT_GT(d.mean, 3.0);  // the expressions really move the face
  }
  // Posed at joy=1 it is the neutral plus that shape.
  const Eigen::MatrixXd joy = rig::pose(r, rig::parse_weights("joy=1"));
  EXPECT_LT((joy - (r.neutral.V + r.find("joy")->D)).cwiseAbs().maxCoeff(), 1e-12);
}
