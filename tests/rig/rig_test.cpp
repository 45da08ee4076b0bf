// The rig: shapes from the sample subject, linear posing, GLB round trip, clear errors.
#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "io/mesh_io.h"
#include "landmarks/facerig48.h"
#include "io/gltf.h"
#include "rig/animate.h"
#include "rig/build.h"
#include "rig/rig.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;

TEST(Rig, BuildsOneShapePerExpressionInTemplateTopology) {
  const auto& r = test::sample_rig();
  EXPECT_EQ(r.neutral.V.rows(), 9648);
  EXPECT_EQ(r.neutral.F.rows(), 18944);
  ASSERT_EQ(r.shapes.size(), 6u);
  for (const char* n : {"joy", "sadness", "fear", "anger", "surprise", "disgust"}) {
    const MorphTarget* s = r.find(n);
    ASSERT_NE(s, nullptr) << n;
    EXPECT_EQ(s->D.rows(), 9648);
    EXPECT_GT(s->D.rowwise().norm().maxCoeff(), 3.0) << n;  // mm: every expression moves something
  }
  // Surprise drops the jaw: the chin moves down (the sample's y is up).
  EXPECT_LT(r.find("surprise")->D(landmarks::index_of("chin"), 1), -5.0);
  // The stable region barely moves once the head motion is removed.
  const Eigen::VectorXd w = rig::stable_region_weights(r.neutral.V);
  double stable = 0;
  int n = 0;
  for (Eigen::Index i = 0; i < w.size(); ++i)
    if (w[i] == 1) stable += r.find("joy")->D.row(i).norm(), ++n;
  EXPECT_LT(stable / n, 1.0);
}

TEST(Rig, PosingIsLinearAndZeroWeightsGiveTheNeutral) {
  const auto& r = test::sample_rig();
  EXPECT_TRUE(rig::pose(r, {}) == r.neutral.V);
  EXPECT_TRUE(rig::pose(r, {{"joy", 0.0}, {"fear", 0.0}}) == r.neutral.V);
  const Eigen::MatrixXd a = rig::pose(r, {{"joy", 1.0}}), b = rig::pose(r, {{"surprise", 1.0}});
  const Eigen::MatrixXd ab = rig::pose(r, {{"joy", 0.6}, {"surprise", 0.3}});
  EXPECT_LT((ab - (r.neutral.V + 0.6 * (a - r.neutral.V) + 0.3 * (b - r.neutral.V))).cwiseAbs().maxCoeff(), 1e-9);
  const Eigen::MatrixXd half = rig::pose(r, {{"joy", 0.5}});
  EXPECT_LT((half - 0.5 * (a + r.neutral.V)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Rig, GlbRoundTripKeepsShapesNamesUnitsAndTexture) {
  const auto& r = test::sample_rig();
  const fs::path p = test::scratch("rig_round_trip") / "sample.glb";
  rig::write_rig(p, r);
  const rig::Rig back = rig::read_rig(p);
  EXPECT_EQ(back.neutral.units, "mm");
  ASSERT_EQ(back.shapes.size(), r.shapes.size());
  EXPECT_LT((back.neutral.V - r.neutral.V).cwiseAbs().maxCoeff(), 1e-4);  // float32 metres
  EXPECT_TRUE(back.neutral.F == r.neutral.F);
  for (std::size_t k = 0; k < r.shapes.size(); ++k) {
    EXPECT_EQ(back.shapes[k].name, r.shapes[k].name);
    EXPECT_LT((back.shapes[k].D - r.shapes[k].D).cwiseAbs().maxCoeff(), 1e-4);
  }
  EXPECT_FALSE(back.neutral.texture.empty());
  EXPECT_EQ(back.metadata.value("convention", ""), "facerig-48");
}

TEST(Rig, BadWeightsAndUnknownShapesAreClearErrors) {
  const auto& r = test::sample_rig();
  EXPECT_NE(error_of([&] { rig::pose(r, {{"smile", 1.0}}); }).find("no shape 'smile'"), std::string::npos);
  EXPECT_NE(error_of([&] { rig::pose(r, {{"smile", 1.0}}); }).find("joy"), std::string::npos);
  EXPECT_NE(error_of([] { rig::parse_weights("joy=0.5,fear"); }).find("'fear'"), std::string::npos);
  EXPECT_NE(error_of([] { rig::parse_weights("joy=abc"); }).find("'joy=abc'"), std::string::npos);
  const auto w = rig::parse_weights(" joy=0.6, surprise=-0.25 ");
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[1].first, "surprise");
  EXPECT_DOUBLE_EQ(w[1].second, -0.25);
}

TEST(RigCli, BuildAndPoseWriteFilesAndRefuseUnknownShapes) {
  const fs::path dir = test::scratch("rig_cli");
  auto r = test::run_cli("build --quiet '" + test::sample_subject().string() + "' -o '" + (dir / "rig.glb").string() +
                         "' --report '" + (dir / "report.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run_cli("pose '" + (dir / "rig.glb").string() + "' --weights joy=1 -o '" + (dir / "joy.ply").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(io::read_mesh(dir / "joy.ply").V.rows(), 9648);
  r = test::run_cli("pose '" + (dir / "rig.glb").string() + "' --weights smile=1 -o '" + (dir / "x.ply").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("rig.glb"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("smile"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.ply"));
  // info describes the rig: its shapes with their sizes and what facerig recorded.
  r = test::run_cli("info --json '" + (dir / "rig.glb").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto info = nlohmann::json::parse(r.output);
  EXPECT_EQ(info["vertices"], 9648);
  EXPECT_EQ(info["shapes"].size(), 6u);
  EXPECT_GT(info["shapes"]["surprise"]["max_displacement"].get<double>(), 5.0);  // mm: the rig's own units
  EXPECT_EQ(info["facerig"]["rig"]["convention"], "facerig-48");
  if (std::system("node --version >/dev/null 2>&1") == 0 &&
      fs::exists(fs::path(FACERIG_SOURCE_DIR) / "tools/js/node_modules/gltf-validator")) {
    const auto v = test::run_cli_command("node '" + (fs::path(FACERIG_SOURCE_DIR) / "tools/js/validate-gltf.js").string() +
                                         "' '" + (dir / "rig.glb").string() + "'");
    EXPECT_EQ(v.exit_code, 0) << v.output;
  }
}

TEST(Rig, AnimationSamplesKeysLinearlyOrEasedAndWritesAValidGlb) {
  const auto& r = test::sample_rig();
  const auto keys = rig::parse_keys("0:neutral; 1:joy=1; 2:joy=1,surprise=0.3; 3:neutral");
  ASSERT_EQ(keys.size(), 4u);
  const auto lin = rig::animate(r, keys, 30, rig::Curve::linear);
  const auto smooth = rig::animate(r, keys, 30, rig::Curve::smooth);
  ASSERT_EQ(lin.times.size(), 91u);  // 3 s at 30 fps, both ends
  Eigen::Index joy = 0, surprise = 0;
  for (Eigen::Index j = 0; j < Eigen::Index(r.shapes.size()); ++j) {
    if (r.shapes[std::size_t(j)].name == "joy") joy = j;
    if (r.shapes[std::size_t(j)].name == "surprise") surprise = j;
  }
  EXPECT_DOUBLE_EQ(lin.weights(30, joy), 1.0);       // t = 1 s: the key itself
  EXPECT_NEAR(lin.weights(60, surprise), 0.3, 1e-12);  // t = 2 s
  EXPECT_NEAR(lin.weights(15, joy), 0.5, 1e-12);     // halfway, linear
  EXPECT_NEAR(smooth.weights(15, joy), 0.5, 1e-12);  // smoothstep(1/2) = 1/2
  EXPECT_NEAR(lin.weights(9, joy), 0.3, 1e-12);      // t = 0.3
  EXPECT_NEAR(smooth.weights(9, joy), 0.09 * (3 - 0.6), 1e-12);
  EXPECT_DOUBLE_EQ(lin.weights(90, joy), 0.0);
  EXPECT_NE(error_of([] { rig::parse_keys("1:joy=1; 0.5:neutral"); }).find("does not come after"), std::string::npos);
  EXPECT_NE(error_of([] { rig::parse_keys("x:joy=1"); }).find("'x:joy=1'"), std::string::npos);
  EXPECT_NE(error_of([&] { rig::animate(r, rig::parse_keys("0:smile=1"), 30, rig::Curve::linear); }).find("smile"),
            std::string::npos);
  // Written as a glTF animation of the node's weights.
  Mesh m = r.neutral;
  m.targets = r.shapes;
  const std::string glb = io::encode_glb(m, {}, &lin);
  std::uint32_t json_len = 0;
  std::memcpy(&json_len, glb.data() + 12, 4);
  const auto j = nlohmann::json::parse(glb.substr(20, json_len));
  ASSERT_EQ(j["animations"].size(), 1u);
  EXPECT_EQ(j["animations"][0]["channels"][0]["target"]["path"], "weights");
  const int input = j["animations"][0]["samplers"][0]["input"], output = j["animations"][0]["samplers"][0]["output"];
  EXPECT_EQ(j["accessors"][input]["count"], 91);
  EXPECT_EQ(j["accessors"][output]["count"], 91 * 6);
}
