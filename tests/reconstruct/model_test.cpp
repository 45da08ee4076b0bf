// Face models in template topology: built from faces (orthogonal modes of one standard
// deviation) and imported from ICT-FaceKit (its identity modes carried onto the template).
#include <gtest/gtest.h>

#include <algorithm>

#include "geometry/mesh_query.h"
#include "io/gltf.h"
#include "landmarks/facerig48.h"
#include "io/mesh_io.h"
#include "io/sfm.h"
#include "core/files.h"
#include "reconstruct/model.h"
#include "rig/build.h"
#include "rig/rig.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;

TEST(Model, FromFacesHasOrthogonalModesOfOneDeviationAndWritesAGlb) {
  std::vector<Mesh> faces;
  for (unsigned seed : {1u, 2u, 3u}) faces.push_back(test::sample_rig(seed).neutral);
  const auto m = reconstruct::model_from_faces(faces, {"s1", "s2", "s3"});
  ASSERT_EQ(m.modes.size(), 2u);
  EXPECT_EQ(m.modes[0].name, "mode_1");
  const double dot = (m.modes[0].D.array() * m.modes[1].D.array()).sum();
  EXPECT_LT(std::abs(dot), 1e-6 * m.modes[0].D.squaredNorm());
  const auto rms = m.mode_rms();
  EXPECT_GT(rms[0], rms[1]);
  EXPECT_GT(rms[1], 0.1);  // mm: the sample people differ
  const fs::path out = test::scratch("model") / "model.glb";
  reconstruct::write_model(out, m);
  const Mesh back = io::read_mesh(out);
  EXPECT_EQ(back.V.rows(), 9648);
  EXPECT_EQ(back.targets.size(), 2u);
  EXPECT_EQ(io::read_gltf_facerig_extras(out)["model"]["modes"].size(), 2u);
  EXPECT_NE(error_of([&] { reconstruct::model_from_faces({faces[0]}, {"s1"}); }).find("two or more"), std::string::npos);
}

TEST(ModelShared, IctIdentityModesBecomeTemplateModes) {
  FACERIG_REQUIRE_SHARED("ict");
  const fs::path ict = test::shared_data() / "ict";
  const auto m = reconstruct::import_ict_model(ict, 10);
  EXPECT_EQ(m.mean.V.rows(), 9648);
  ASSERT_EQ(m.modes.size(), 10u);
  // The mean lies on ICT's neutral (mm), and mode 1 lies on identity000's surface.
  const Mesh neutral = io::read_mesh(ict / "generic_neutral_mesh.obj", {.load_texture = false});
  const Mesh id0 = io::read_mesh(ict / "identities/identity000.obj", {.load_texture = false});
  const geometry::MeshQuery qn(neutral.V * 10, neutral.F), q0(id0.V * 10, neutral.F);
  // (Template vertices over the eye holes keep their smooth positions: the 95th percentile.)
  std::vector<double> on_mean, on_mode;
  for (Eigen::Index i = 0; i < m.mean.V.rows(); i += 7) {
    const auto a = qn.closest_point(m.mean.V.row(i).transpose(), 10.0);
    const auto b = q0.closest_point((m.mean.V.row(i) + m.modes[0].D.row(i)).transpose(), 10.0);
    on_mean.push_back(a ? a->distance : 1e9);
    on_mode.push_back(b ? b->distance : 1e9);
  }
  std::sort(on_mean.begin(), on_mean.end());
  std::sort(on_mode.begin(), on_mode.end());
  // The mean is moved along its normals to ICT's smooth shading (a few hundredths of a mm
  // mostly, tenths where ICT's triangles are large); the mode keeps that offset.
  EXPECT_LT(on_mean[on_mean.size() / 2], 0.05);
  EXPECT_LT(on_mode[on_mode.size() / 2], 0.05);
  EXPECT_LT(on_mean[on_mean.size() * 95 / 100], 0.35);
  EXPECT_LT(on_mode[on_mode.size() * 95 / 100], 0.35);
  // Its shading is ICT's: the angle to ICT's smooth normals is under half what the template
  // laid on ICT's flat triangles shows (2.1 degrees mean, 5.3 p95 before).
  ASSERT_TRUE(m.resampling.has_value());
  EXPECT_LT(m.resampling->smooth_mean_deg, 0.5 * m.resampling->flat_mean_deg);
  EXPECT_LT(m.resampling->smooth_p95_deg, 0.6 * m.resampling->flat_p95_deg);
  EXPECT_LT(m.resampling->moved_mean_mm, 0.1);
  const auto rms = m.mode_rms();
  EXPECT_GT(rms[0], 1.0);  // mm: identities differ by millimetres
  EXPECT_LT(rms[0], 20.0);
  EXPECT_NE(error_of([&] { reconstruct::import_ict_model(test::scratch("model_empty")); }).find("generic_neutral_mesh.obj"),
            std::string::npos);
}

TEST(ModelShared, IctExpressionsBecomeTemplateExpressions) {
  FACERIG_REQUIRE_SHARED("ict");
  const fs::path ict = test::shared_data() / "ict";
  const auto m = reconstruct::import_ict_model(ict, 2, {}, ict / "expressions");
  std::size_t n_obj = 0;
  for (const auto& e : fs::directory_iterator(ict / "expressions")) n_obj += e.path().extension() == ".obj";
  ASSERT_EQ(m.expressions.size(), n_obj);
  // jawOpen moves the chin down by centimetres and the forehead hardly at all (mm, template ids).
  const auto jaw = std::find_if(m.expressions.begin(), m.expressions.end(), [](const auto& e) { return e.name == "jawOpen"; });
  ASSERT_NE(jaw, m.expressions.end());
  const int chin = landmarks::index_of("chin"), forehead_c = landmarks::index_of("forehead_c");
  EXPECT_LT(jaw->D(chin, 1), -5.0);
  EXPECT_LT(jaw->D.row(forehead_c).norm(), 0.5);
  EXPECT_NE(error_of([&] { reconstruct::import_ict_model(ict, 2, {}, test::scratch("no_expressions")); }).find("no_expressions"),
            std::string::npos);
}

TEST(ModelShared, SurreyFaceModelReadsExactlyAndImportsWithItsExpressions) {
  FACERIG_REQUIRE_SHARED("sfm");
  const fs::path sfm = test::shared_data() / "sfm";
  // The reference values of ../shared/data/sfm/README.md.
  const io::SfmShapeModel m = io::read_sfm_shape(sfm / "sfm_shape_3448.bin");
  ASSERT_EQ(m.mean.rows(), 3448);
  EXPECT_EQ(m.basis.cols(), 63);
  EXPECT_EQ(m.F.rows(), 6736);
  EXPECT_NEAR(m.mean(0, 0), -54.126328, 1e-5);
  EXPECT_NEAR(m.mean(1, 2), -75.431709, 1e-5);
  EXPECT_NEAR(m.basis(1, 0), -0.0013528254, 1e-9);
  EXPECT_NEAR(m.eigenvalues[0], 56502.37, 0.01);
  EXPECT_EQ(m.F(0, 0), 845);
  EXPECT_EQ(m.F(6735, 2), 3447);
  EXPECT_NEAR(m.uv(0, 0), 0.18880811333656311, 1e-15);
  const auto bs = io::read_sfm_blendshapes(sfm / "expression_blendshapes_3448.bin", 3448);
  ASSERT_EQ(bs.size(), 6u);
  EXPECT_EQ(bs[5].name, "surprise");
  EXPECT_NEAR(bs[5].D(0, 1), -13.19696, 1e-4);
  // Imported: modes of one standard deviation and the six expressions on the template.
  const auto model = reconstruct::import_sfm_model(sfm / "sfm_shape_3448.bin", sfm / "expression_blendshapes_3448.bin", 63);
  EXPECT_EQ(model.mean.V.rows(), 9648);
  EXPECT_EQ(model.modes.size(), 63u);
  ASSERT_EQ(model.expressions.size(), 6u);
  EXPECT_EQ(model.expressions[3].name, "joy");  // happiness, by facerig's name
  const auto rms = model.mode_rms();
  EXPECT_GT(rms[0], rms[62]);
  EXPECT_GT(rms[0], 2.0);
  // A truncated file is refused, naming it.
  const fs::path bad = test::scratch("model_sfm") / "short.bin";
  write_file_atomically(bad, read_file(sfm / "sfm_shape_3448.bin").substr(0, 5000));
  EXPECT_NE(error_of([&] { io::read_sfm_shape(bad); }).find("short.bin"), std::string::npos);
}
