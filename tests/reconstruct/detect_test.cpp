// Automatic landmarks: a model of three sample people finds the 48 points on a fourth
// person's raw scan, also turned 30 degrees and with a hole.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "core/files.h"
#include "core/image.h"
#include "io/mesh_io.h"
#include "rig/rig.h"
#include "io/subject.h"
#include "reconstruct/detect.h"
#include "reconstruct/detect_texture.h"
#include "reconstruct/detect_verdict.h"
#include "reconstruct/model.h"
#include "reconstruct/ibug_layout.h"
#include "landmarks/ibug68.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

// Three sample people: their neutrals' modes, and their rigs' shapes as the expressions.
const reconstruct::FaceModel& people_model() {
  static const reconstruct::FaceModel m = [] {
    std::vector<Mesh> faces;
    std::vector<rig::Rig> rigs;
    for (unsigned seed : {1u, 2u, 3u}) {
      faces.push_back(test::sample_rig(seed).neutral);
      rigs.push_back(test::sample_rig(seed));
    }
    reconstruct::FaceModel model = reconstruct::model_from_faces(faces, {"s1", "s2", "s3"});
    reconstruct::set_expressions_from_rigs(model, rigs);
    return model;
  }();
  return m;
}

// Person 4's subject with no landmark files: a subject.json naming the meshes only.
fs::path bare_subject(const std::string& name) {
  const fs::path src = test::sample_subject(4), dir = test::scratch(name);
  auto doc = nlohmann::json::parse(read_file(src / "subject.json"));
  for (auto& [expr, e] : doc["expressions"].items()) {
    e["mesh"] = (src / e["mesh"].get<std::string>()).string();
    e.erase("landmarks");
  }
  write_file_atomically(dir / "subject.json", doc.dump(1));
  return dir;
}

// Mean distance between corresponding rows.
double mean_apart(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) { return (A - B).rowwise().norm().mean(); }

struct Scan {
  Mesh mesh;
  landmarks::Landmarks truth;
};

Scan person4() {
  const fs::path dir = test::sample_subject(4);
  Scan s{io::read_mesh(dir / "neutral.ply", {.load_texture = false}), landmarks::read_landmarks(dir / "neutral.landmarks.json")};
  return s;
}

std::pair<double, double> errors(const landmarks::Landmarks& a, const landmarks::Landmarks& b) {
  const Eigen::VectorXd d = (a.P - b.P).rowwise().norm();
  return {d.mean(), d.maxCoeff()};
}

}  // namespace

TEST(DetectLandmarks, FindsTheFortyEightPointsOnANewPersonsScan) {
  const Scan s = person4();
  const geometry::MeshQuery q(s.mesh.V, s.mesh.F);
  const auto r = reconstruct::detect_landmarks(s.mesh, q, people_model(), {}, "person4");
  const auto [mean, worst] = errors(r.landmarks, s.truth);
  std::printf("detected on a new person: %.2f mm mean, %.2f mm worst\n", mean, worst);
  EXPECT_LT(mean, 2.5) << "mm";
  EXPECT_LT(worst, 6.0) << "mm";
  EXPECT_NEAR(r.pose.scale, 1.0, 0.1);
  double conf = 0;
  for (double c : r.confidence) conf += c / landmarks::kCount;
  EXPECT_GT(conf, 0.5);
  // The confidence is how firmly the scan's shape pins a point: the nose tip and the eye
  // corners more than the flat cheek and forehead, where a point can slide unseen.
  auto conf_of = [&](const char* n) { return r.confidence[std::size_t(landmarks::index_of(n))]; };
  for (const char* pinned : {"nose_tip", "eye_inner_r", "eye_inner_l"})
    for (const char* flat : {"cheek_l", "cheek_r", "forehead_c"}) EXPECT_GT(conf_of(pinned), conf_of(flat)) << pinned << " " << flat;
}

namespace {

// Sample person 1's neutral with its upper half (above the nose bridge) 15 % taller, and the
// facerig-48 points the rule gives on it (its iBUG points from the template's layout).
struct TallFace {
  Mesh a, tall;
  Eigen::Matrix3d axes;  // rows: left, up, out (a's)
  landmarks::Landmarks a_landmarks, truth;
};
TallFace tall_face() {
  TallFace t;
  t.a = test::sample_rig(1).neutral;
  t.a_landmarks.P = t.a.V.topRows(landmarks::kCount);
  t.axes = landmarks::face_axes(t.a_landmarks);
  const Eigen::RowVector3d bridge = t.a_landmarks[landmarks::index_of("nose_bridge")];
  t.tall = t.a;
  for (Eigen::Index i = 0; i < t.tall.V.rows(); ++i) {
    const double up = (t.a.V.row(i) - bridge).dot(t.axes.row(1));
    if (up > 0) t.tall.V.row(i) += 0.15 * up * t.axes.row(1);
  }
  const geometry::MeshQuery q(t.tall.V, t.tall.F);
  landmarks::Ibug68 ib;
  const auto& layout = reconstruct::template_ibug68();
  for (int i = 0; i < landmarks::ibug::kCount; ++i)
    if (layout[std::size_t(i)]) ib.points[std::size_t(i)] = layout[std::size_t(i)]->on(t.tall.V, t.tall.F).transpose();
  t.truth = landmarks::landmarks_from_ibug68(ib, q, "tall").landmarks;
  return t;
}

}  // namespace

// A constructed point (landmarks-48.md: a frontal ray from a guide among the iBUG points) moves
// with the face's proportions, so it is found by the rule on the fitted face, not at the model's
// template vertex (where the rule fell on its mean). On the tall face, and a model of it and
// the face it was made from, the forehead's guides lie 0.33 h above the brows, not 0.33 h
// stretched: several mm below where its vertices went.
TEST(DetectLandmarks, ConstructedPointsFollowTheRuleOnTheFittedFace) {
  const TallFace t = tall_face();
  const reconstruct::FaceModel model = reconstruct::model_from_faces({t.a, t.tall}, {"a", "tall"});
  const geometry::MeshQuery q(t.tall.V, t.tall.F);
  const auto r = reconstruct::detect_landmarks(t.tall, q, model, {}, "tall");
  for (const char* name : {"forehead_l", "forehead_c", "forehead_r"}) {
    const int k = landmarks::index_of(name);
    const double by_rule = (r.landmarks.P.row(k) - t.truth.P.row(k)).norm();
    const double at_vertex = (t.tall.V.row(k) - t.truth.P.row(k)).norm();
    std::printf("%s: %.2f mm from the rule's point, the template vertex %.2f\n", name, by_rule, at_vertex);
    EXPECT_GT(at_vertex, 3.0) << name << ": the stretch should move the rule's point off the vertex";
    EXPECT_LT(by_rule, 0.5) << name;
  }
}

// Where the rule's ray misses the model (a model whose forehead ends below the forehead's
// guides, as ICT's does on a tall forehead), the scan, which goes on, is where the rule falls.
TEST(DetectLandmarks, AConstructedPointBeyondTheModelsEdgeFallsOnTheScan) {
  const TallFace t = tall_face();
  const Eigen::RowVector3d brow = t.a_landmarks[landmarks::index_of("brow_mid_l")];
  const double h = landmarks::face_size(t.a_landmarks);
  // The model's two faces lose their forehead above 0.15 h over the brows: folded a metre back,
  // out of every ray's and match's reach.
  auto cut = [&](Mesh m) {
    for (Eigen::Index i = 0; i < m.V.rows(); ++i)
      if ((t.a.V.row(i) - brow).dot(t.axes.row(1)) > 0.15 * h) m.V.row(i) -= 1000 * t.axes.row(2);
    return m;
  };
  const reconstruct::FaceModel model = reconstruct::model_from_faces({cut(t.a), cut(t.tall)}, {"a", "tall"});
  const geometry::MeshQuery q(t.tall.V, t.tall.F);
  const auto r = reconstruct::detect_landmarks(t.tall, q, model, {}, "tall");
  for (const char* name : {"forehead_l", "forehead_c", "forehead_r"}) {
    const int k = landmarks::index_of(name);
    EXPECT_EQ(r.found[std::size_t(k)], reconstruct::DetectResult::Found::rule_on_scan) << name;
    const double by_rule = (r.landmarks.P.row(k) - t.truth.P.row(k)).norm();
    std::printf("%s beyond the model's edge: %.2f mm from the rule's point on the scan\n", name, by_rule);
    EXPECT_LT(by_rule, 0.5) << name;
  }
}

TEST(DetectLandmarks, ATurnedScanWithAHoleStillGivesThePoints) {
  Scan s = person4();
  // Turned 30 degrees about the vertical and 10 about the horizontal, around the face.
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitX())).toRotationMatrix();
  const Eigen::RowVector3d c = s.mesh.V.colwise().mean();
  s.mesh.V = ((s.mesh.V.rowwise() - c) * R.transpose()).rowwise() + c;
  s.truth.P = ((s.truth.P.rowwise() - c) * R.transpose()).rowwise() + c;
  // A hole in the left cheek (12 mm around it).
  const Eigen::RowVector3d cheek = s.truth.P.row(landmarks::index_of("cheek_l"));
  std::vector<Eigen::Index> keep;
  for (Eigen::Index f = 0; f < s.mesh.F.rows(); ++f) {
    const Eigen::RowVector3d m = (s.mesh.V.row(s.mesh.F(f, 0)) + s.mesh.V.row(s.mesh.F(f, 1)) + s.mesh.V.row(s.mesh.F(f, 2))) / 3;
    if ((m - cheek).norm() > 12) keep.push_back(f);
  }
  Eigen::MatrixXi F(Eigen::Index(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i) F.row(Eigen::Index(i)) = s.mesh.F.row(keep[i]);
  ASSERT_LT(F.rows(), s.mesh.F.rows() - 100);
  s.mesh.F = F;
  const geometry::MeshQuery q(s.mesh.V, s.mesh.F);
  const auto r = reconstruct::detect_landmarks(s.mesh, q, people_model(), {}, "person4 turned");
  const auto [mean, worst] = errors(r.landmarks, s.truth);
  std::printf("turned 30 and 10 degrees, with a hole: %.2f mm mean, %.2f mm worst\n", mean, worst);
  EXPECT_LT(mean, 3.0) << "mm";
  EXPECT_NEAR(r.pose.rotation_degrees(), 31.5, 4.0);
  // The point in the hole is the least sure of the cheeks.
  EXPECT_LT(r.confidence[std::size_t(landmarks::index_of("cheek_l"))], r.confidence[std::size_t(landmarks::index_of("cheek_r"))]);
}

TEST(DetectLandmarks, ShouldersScannedApartFromTheFaceDoNotTurnIt) {
  // A scanner that sees the shoulders below a shadow under the jaw: a curved plate as wide as
  // 1.5 faces are tall, apart from the face, below it and sloping back, with as many vertices.
  // It turns the whole scan's principal axes by 56 degrees, and the coarse search from those
  // axes alone put the points 157 mm off; the face's own piece is not turned (sim-dev
  // ict-s003's shoulders turn them 24 degrees: its neutral's points were 19 mm off).
  Scan s = person4();
  const Eigen::RowVector3d lo = s.mesh.V.colwise().minCoeff(), hi = s.mesh.V.colwise().maxCoeff();
  const double h = hi.y() - lo.y();
  const int n = int(std::sqrt(double(s.mesh.V.rows())));
  const Eigen::Index base = s.mesh.V.rows();
  s.mesh.V.conservativeResize(base + Eigen::Index(n) * n, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double u = double(i) / (n - 1) - 0.5, v = double(j) / (n - 1);  // across, down
      s.mesh.V.row(base + Eigen::Index(i) * n + j) << 0.5 * (lo.x() + hi.x()) + 1.5 * h * u, lo.y() - 0.15 * h - 0.6 * h * v,
          lo.z() - 1.5 * h * v - 0.6 * h * u * u;
    }
  const Eigen::Index f0 = s.mesh.F.rows();
  s.mesh.F.conservativeResize(f0 + 2 * Eigen::Index(n - 1) * (n - 1), 3);
  for (int i = 0, k = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const int a = int(base) + i * n + j;
      s.mesh.F.row(f0 + k++) << a, a + n, a + 1;
      s.mesh.F.row(f0 + k++) << a + 1, a + n, a + n + 1;
    }
  {
    auto tall = [](const Eigen::MatrixXd& P) {
      const Eigen::MatrixXd C = P.rowwise() - P.colwise().mean();
      return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C.transpose() * C).eigenvectors().col(2).eval();
    };
    const double turned = std::acos(std::abs(tall(s.mesh.V).dot(tall(s.mesh.V.topRows(base))))) * 180 / M_PI;
    ASSERT_GT(turned, 40) << "degrees: the shoulders should turn the whole scan's axes";
  }
  const geometry::MeshQuery q(s.mesh.V, s.mesh.F);
  const auto r = reconstruct::detect_landmarks(s.mesh, q, people_model(), {}, "person4 with shoulders");
  const auto [mean, worst] = errors(r.landmarks, s.truth);
  std::printf("with shoulders apart from the face: %.2f mm mean, %.2f mm worst\n", mean, worst);
  EXPECT_LT(mean, 2.5) << "mm";
  EXPECT_NEAR(r.pose.scale, 1.0, 0.1);
}

TEST(DetectLandmarks, CliWritesALandmarkFileWithConfidencesAndRefusesWhatItCannotDo) {
  const fs::path dir = test::scratch("detect-cli");
  reconstruct::write_model(dir / "model.glb", people_model());
  const fs::path scan = test::sample_subject(4) / "neutral.ply";
  const std::string base = "landmarks detect '" + scan.string() + "' --model '" + (dir / "model.glb").string() + "'";
  // A model of three people cannot lie as close on a fourth as a full model would (0.35 mm RMS,
  // 0.0030 h): the verdict is "not sure" (exit 3), and the file is written all the same; its
  // points are in fact within 2.5 mm.
  auto r = test::run_cli(base + " -o '" + (dir / "lm.json").string() + "' --report '" + (dir / "r.json").string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("landmarks detect: not sure, check "), std::string::npos) << r.output;
  const auto lm = landmarks::read_landmarks(dir / "lm.json");
  EXPECT_LT(errors(lm, person4().truth).first, 2.5);
  // The report says where each point was read: an iBUG point at the model's vertex, a
  // constructed one by the rule on the fitted face.
  const auto report = nlohmann::json::parse(read_file(dir / "r.json"));
  EXPECT_EQ(report["points"]["nose_tip"]["found"], "model vertex");
  EXPECT_EQ(report["points"]["cheek_r"]["found"], "rule on the fitted face");
  // The sample people's surprise opens the jaw: that is the expression the open-jaw starts use,
  // unless --open-jaw 0 turns them off; a weight beyond the expressions' 1.5 is refused.
  EXPECT_EQ(report["open_jaw"]["expression"], "surprise");
  r = test::run_cli(base + " --open-jaw 0 -o '" + (dir / "oj.json").string() + "' --report '" + (dir / "oj.r.json").string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 3) << r.output;
  EXPECT_EQ(nlohmann::json::parse(read_file(dir / "oj.r.json"))["open_jaw"]["expression"], "");
  r = test::run_cli(base + " --open-jaw 2 -o '" + (dir / "oj2.json").string() + "' --quiet");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--open-jaw"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "oj2.json"));
  r = test::run_cli("landmarks check '" + (dir / "lm.json").string() + "' '" + scan.string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // --use-texture on a textured scan reports what it moved; on a scan without a texture it is refused.
  r = test::run_cli(base + " --use-texture -o '" + (dir / "tex.json").string() + "' --report '" + (dir / "tex.r.json").string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 3) << r.output;
  EXPECT_TRUE(nlohmann::json::parse(read_file(dir / "tex.r.json")).contains("texture"));
  EXPECT_LT(errors(landmarks::read_landmarks(dir / "tex.json"), person4().truth).first, 2.5);
  Mesh bare;
  bare.V = person4().mesh.V;
  bare.F = person4().mesh.F;
  io::write_mesh(dir / "bare.ply", bare);
  r = test::run_cli("landmarks detect '" + (dir / "bare.ply").string() + "' --model '" + (dir / "model.glb").string() +
                    "' --use-texture -o '" + (dir / "t.json").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("no registered texture"), std::string::npos) << r.output;
  r = test::run_cli("landmarks detect '" + scan.string() + "' --model '" + scan.string() + "' -o '" + (dir / "m.json").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir / "t.json"));
  EXPECT_FALSE(fs::exists(dir / "m.json"));
}

TEST(DetectVerdict, LimitsOnAResultMadeByHand) {
  reconstruct::DetectResult r;
  r.face_size = 100;
  r.fit_rms = 0.2;  // 0.002 h: a close fit
  r.units_scale = 1;
  r.pose.scale = 1.01;
  r.local_rms.fill(0.1);
  r.local_rms[5] = 0.7;  // 0.007 h: that point is named
  auto v = reconstruct::judge_detection(r);
  EXPECT_TRUE(v.sure);
  ASSERT_EQ(v.check.size(), 1u);
  EXPECT_EQ(v.check[0], 5);
  r.fit_rms = 0.3;  // 0.003 h
  v = reconstruct::judge_detection(r);
  EXPECT_FALSE(v.sure);
  ASSERT_EQ(v.reasons.size(), 1u);
  EXPECT_NE(v.reasons[0].find("from the scan"), std::string::npos) << v.reasons[0];
  r.scan_roughness = 0.2;  // a noisier scanner: 2.2 x 0.2 = 0.44 allowed
  EXPECT_TRUE(reconstruct::judge_detection(r).sure);
  r.scan_roughness = 0;
  EXPECT_EQ(v.check.size(), std::size_t(landmarks::kCount));  // the whole fit in doubt: every point, worst first
  EXPECT_EQ(v.check[0], 5);
  EXPECT_NE(reconstruct::check_list(v).find("every point (worst "), std::string::npos);
  r.fit_rms = 0.2;
  r.pose.scale = 1.3;  // the runaway: 30 % larger than the units say
  v = reconstruct::judge_detection(r);
  EXPECT_FALSE(v.sure);
  EXPECT_NE(v.reasons.at(0).find("30 % larger"), std::string::npos) << v.reasons[0];
  r.units_scale = 0;  // the size was searched for: no size to hold it to
  EXPECT_TRUE(reconstruct::judge_detection(r).sure);
}

TEST(DetectVerdict, AFaceNoModelCanFitIsNotSureAndTheFileIsStillWritten) {
  // Person 4 stretched 1.35 times along the face's height: a face the three-person model cannot
  // make. The fit may land near the features, but it cannot lie on the scan: the CLI says "not
  // sure" with exit status 3, names the points to check, and writes the file all the same.
  const fs::path dir = test::scratch("detect-verdict");
  reconstruct::write_model(dir / "model.glb", people_model());
  Mesh m = person4().mesh;
  const double cy = m.V.col(1).mean();
  m.V.col(1) = ((m.V.col(1).array() - cy) * 1.35 + cy).matrix();
  io::write_mesh(dir / "long.ply", m);
  auto r = test::run_cli("landmarks detect '" + (dir / "long.ply").string() + "' --model '" + (dir / "model.glb").string() +
                         "' -o '" + (dir / "lm.json").string() + "' --report '" + (dir / "r.json").string() + "' --quiet");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("landmarks detect: not sure, check "), std::string::npos) << r.output;
  ASSERT_TRUE(fs::exists(dir / "lm.json"));
  EXPECT_EQ(landmarks::read_landmarks(dir / "lm.json").P.rows(), landmarks::kCount);
  const auto rep = nlohmann::json::parse(read_file(dir / "r.json"));
  EXPECT_FALSE(rep["verdict"]["sure"].get<bool>());
  EXPECT_FALSE(rep["verdict"]["check"].empty());
}

TEST(DetectVerdict, SureOnScansItFitsNotSureOnAFaceItCannotMake) {
  // The scanner of the held-out checks (sim-dev, ICT-FaceKit's model with its expressions):
  // ict-s001's and ict-s003's neutrals (ict-s003: bald, the head tilted back, the shoulders
  // scanned apart from the face, which turn the whole scan's axes 24 degrees) are found to
  // within 2 mm mean of the truth and judged sure; sfm-s001's, a Surrey-model person the ICT
  // model cannot make, lands about 4 mm off and is judged not sure.
  const fs::path shared = test::shared_data();
  if (shared.empty() || !fs::exists(shared / "ict" / "expressions") || !fs::exists(shared / "sim-dev" / "ict-s003") ||
      !fs::exists(shared / "sim-dev" / "sfm-s001"))
    GTEST_SKIP() << "needs ../shared/data (ict, sim-dev/ict-s001, ict-s003, sfm-s001)";
  const fs::path dir = test::scratch("detect-verdict-sim");
  auto r = test::run_cli("model import --ict '" + (shared / "ict").string() + "' --expressions '" +
                         (shared / "ict" / "expressions").string() + "' --max-modes 100 --quiet -o '" + (dir / "ict.glb").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const auto& [subject, sure] : {std::pair<const char*, bool>{"ict-s001", true}, {"ict-s003", true}, {"sfm-s001", false}}) {
    const fs::path scan = shared / "sim-dev" / subject / "neutral.ply", out = dir / (std::string(subject) + ".json");
    r = test::run_cli("landmarks detect '" + scan.string() + "' --model '" + (dir / "ict.glb").string() + "' -o '" +
                      out.string() + "' --quiet");
    EXPECT_EQ(r.exit_code, sure ? 0 : 3) << subject << ": " << r.output;
    ASSERT_TRUE(fs::exists(out));
    const landmarks::Landmarks found = landmarks::read_landmarks(out);
    const auto truth = nlohmann::json::parse(read_file(shared / "sim-dev" / subject / "gt" / "neutral.landmarks.gt.json"));
    double sum = 0;
    for (int k = 0; k < landmarks::kCount; ++k) {
      const auto& t = truth["landmarks_material_snapped"][std::string(landmarks::names()[std::size_t(k)])];
      sum += (found.P.row(k) - Eigen::RowVector3d(t[0].get<double>(), t[1].get<double>(), t[2].get<double>())).norm();
    }
    const double mean_mm = sum / landmarks::kCount;
    if (sure) EXPECT_LT(mean_mm, 2.0) << subject;
    else EXPECT_GT(mean_mm, 2.0) << subject << ": judged not sure, yet right";
  }
}

TEST(DetectLandmarks, ModelExpressionsFromRigsAreTurnedIntoTheModelsFrame) {
  // A rig turned 90 degrees brings the same expressions as the rig itself.
  const rig::Rig& a = test::sample_rig(1);
  rig::Rig b = a;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  b.neutral.V = a.neutral.V * R.transpose();
  for (auto& t : b.shapes) t.D = t.D * R.transpose();
  reconstruct::FaceModel m = reconstruct::model_from_faces({a.neutral, test::sample_rig(2).neutral}, {"a", "s2"});
  reconstruct::FaceModel from_a = m, from_b = m;
  reconstruct::set_expressions_from_rigs(from_a, {a});
  reconstruct::set_expressions_from_rigs(from_b, {b});
  ASSERT_EQ(from_a.expressions.size(), a.shapes.size());
  for (std::size_t k = 0; k < a.shapes.size(); ++k) {
    EXPECT_EQ(from_b.expressions[k].name, a.shapes[k].name);
    EXPECT_LT(test::worst(from_a.expressions[k].D, from_b.expressions[k].D), 1e-6);
    EXPECT_GT(from_a.expressions[k].D.rowwise().norm().maxCoeff(), 1.0);  // mm: a real expression
  }
}

TEST(DetectLandmarks, BuildFindsTheLandmarksOfScansWithoutFilesAndGivesTheSameRig) {
  const fs::path dir = bare_subject("detect-build"), model = dir / "model.glb", out = dir / "out" / "rig.glb";
  reconstruct::write_model(model, people_model());
  auto r = test::run_cli("build '" + dir.string() + "' -o '" + out.string() + "' --quiet");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--detect-landmarks"), std::string::npos) << r.output;
  r = test::run_cli("build '" + dir.string() + "' --detect-landmarks -o '" + out.string() + "' --quiet");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--model"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // The three-person model's verdict on person 4 is "not sure" (see the CLI test): the build
  // stops (exit 3), naming the file to mend and --accept-unsure, and writes no rig.
  r = test::run_cli("build '" + dir.string() + "' --detect-landmarks --model '" + model.string() + "' -o '" + out.string() + "' --quiet");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("--accept-unsure"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  r = test::run_cli("build '" + dir.string() + "' --detect-landmarks --model '" + model.string() + "' -o '" + out.string() +
                    "' --report '" + (dir / "r.json").string() + "' --accept-unsure --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Each capture's points are written beside the rig, close to the given ones.
  const fs::path given = test::sample_subject(4);
  for (const char* e : {"neutral", "joy", "surprise"}) {
    const auto lm = landmarks::read_landmarks(dir / "out" / "rig-landmarks" / (std::string(e) + ".landmarks.json"));
    EXPECT_LT(errors(lm, landmarks::read_landmarks(given / (std::string(e) + ".landmarks.json"))).first, 2.5) << e;
  }
  // The rig's shapes against the rig from the given landmarks (measured 0.5-0.8 mm apart,
  // for shapes of 1-5 mm).
  const rig::Rig detected = rig::read_rig(out), &from_given = test::sample_rig(4);
  ASSERT_EQ(detected.shapes.size(), from_given.shapes.size());
  for (const auto& shape : from_given.shapes) {
    const auto* d = detected.find(shape.name);
    ASSERT_NE(d, nullptr) << shape.name;
    const double apart = mean_apart(d->D, shape.D), size = shape.D.rowwise().norm().mean();
    std::printf("%-9s detected - given %.2f mm mean (the shape: %.2f)\n", shape.name.c_str(), apart, size);
    EXPECT_LT(apart, 1.5) << shape.name;
    EXPECT_LT(apart, 0.6 * size + 0.3) << shape.name;
  }
  const auto report = nlohmann::json::parse(read_file(dir / "r.json"));
  EXPECT_EQ(report["detected_landmarks"].size(), 7u);
  EXPECT_FALSE(report["detected_landmarks"]["neutral"]["verdict"]["sure"].get<bool>());
}

TEST(DetectLandmarks, TransferFindsTheTargetScansLandmarks) {
  const fs::path dir = test::scratch("detect-transfer"), model = dir / "model.glb", base = dir / "base.glb";
  reconstruct::write_model(model, people_model());
  rig::write_rig(base, test::sample_rig(1));
  const fs::path scan = test::sample_subject(4) / "neutral.ply";
  // "Not sure" with the three-person model: no rig, the points written; --accept-unsure goes on.
  auto r = test::run_cli("transfer '" + base.string() + "' --to '" + scan.string() + "' --detect-landmarks --model '" +
                         model.string() + "' -o '" + (dir / "t.glb").string() + "' --quiet");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_FALSE(fs::exists(dir / "t.glb"));
  EXPECT_TRUE(fs::exists(dir / "t.landmarks.json"));
  r = test::run_cli("transfer '" + base.string() + "' --to '" + scan.string() + "' --detect-landmarks --model '" +
                    model.string() + "' -o '" + (dir / "t.glb").string() + "' --accept-unsure --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run_cli("transfer '" + base.string() + "' --to '" + scan.string() + "' --landmarks '" +
                    (test::sample_subject(4) / "neutral.landmarks.json").string() + "' -o '" + (dir / "g.glb").string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const rig::Rig detected = rig::read_rig(dir / "t.glb"), given = rig::read_rig(dir / "g.glb");
  ASSERT_EQ(detected.shapes.size(), given.shapes.size());
  EXPECT_LT(mean_apart(detected.neutral.V, given.neutral.V), 2.0);  // mm: the same face, sampled a little apart
  for (std::size_t k = 0; k < given.shapes.size(); ++k) EXPECT_LT(mean_apart(detected.shapes[k].D, given.shapes[k].D), 1.0) << given.shapes[k].name;
  r = test::run_cli("transfer '" + base.string() + "' --to '" + scan.string() + "' --detect-landmarks -o '" + (dir / "x.glb").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir / "x.glb"));
}

TEST(DetectLandmarks, RenderDrawsThePointsOnTheFace) {
  const fs::path dir = test::scratch("detect-render");
  const fs::path scan = test::sample_subject(4) / "neutral.ply", lm = test::sample_subject(4) / "neutral.landmarks.json";
  // The compared set 4 mm to the subject's left of the first: both show.
  landmarks::Landmarks other = landmarks::read_landmarks(lm);
  other.P.col(0).array() += 4.0;
  landmarks::write_landmarks(dir / "other.json", other);
  auto r = test::run_cli("render '" + scan.string() + "' --landmarks '" + lm.string() + "' --compare '" + (dir / "other.json").string() +
                         "' -o '" + (dir / "p.png").string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Image im = read_image(dir / "p.png");
  int red = 0, blue = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const auto* p = im.at(x, y);
      red += p[0] > 200 && p[1] < 60 && p[2] < 60;
      blue += p[2] > 200 && p[0] < 60 && p[1] < 90;
    }
  // 48 dots of 5 by 5 pixels or more in each colour (a few overlap where points are close).
  EXPECT_GT(red, 48 * 20);
  EXPECT_GT(blue, 48 * 10);
  r = test::run_cli("render '" + scan.string() + "' --compare '" + lm.string() + "' -o '" + (dir / "q.png").string() + "'");
  EXPECT_NE(r.exit_code, 0);
}

TEST(DetectLandmarks, TextureMovesLipAndLidPointsToTheEdgesTheyStandFor) {
  // A flat patch (mm, facing +z) whose texture is skin with a red lip above y = 0 and a dark
  // lid line at y = 10: geometry cannot say where those are, the texture can.
  const int n = 61;
  Mesh m;
  m.V.resize(n * n, 3);
  m.TC.resize(n * n, 2);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.V.row(j * n + i) << -15 + 0.5 * i, -10 + 0.5 * j, 0;
      m.TC.row(j * n + i) << i / double(n - 1), j / double(n - 1);
    }
  m.F.resize(2 * (n - 1) * (n - 1), 3);
  for (int j = 0, f = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      m.F.row(f++) << j * n + i, j * n + i + 1, (j + 1) * n + i + 1;
      m.F.row(f++) << j * n + i, (j + 1) * n + i + 1, (j + 1) * n + i;
    }
  m.FTC = m.F;
  m.texture.width = m.texture.height = 300;
  m.texture.channels = 3;
  m.texture.pixels.resize(300 * 300 * 3);
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 300; ++x) {
      const double ymm = -10 + 30.0 * (299 - y) / 299;  // image rows top down, v up
      std::uint8_t* p = m.texture.at(x, y);
      const bool lip = ymm > 0 && ymm < 6, lid = std::abs(ymm - 10) < 0.6;
      p[0] = lid ? 40 : lip ? 190 : 200;
      p[1] = lid ? 30 : lip ? 80 : 150;
      p[2] = lid ? 30 : lip ? 90 : 130;
    }
  const geometry::MeshQuery q(m.V, m.F);
  landmarks::Landmarks lm;
  lm.P.setZero(landmarks::kCount, 3);
  for (int k = 0; k < landmarks::kCount; ++k) lm.P.row(k) << 0, 15, 0;  // flat skin: nothing to find
  lm.P.row(landmarks::index_of("lip_lower_outer_l")) << 2, 1.5, 0;       // 1.5 mm inside the lip
  lm.P.row(landmarks::index_of("lip_upper_outer_l")) << 2, 4.5, 0;       // 1.5 mm inside its top edge at 6
  lm.P.row(landmarks::index_of("eye_upper_l")) << -5, 11.2, 0;           // 1.2 mm above the lid line
  const auto t = reconstruct::refine_with_texture(lm, m, q, Eigen::Matrix3d::Identity(), 3.6);
  EXPECT_NEAR(t.landmarks.P(landmarks::index_of("lip_lower_outer_l"), 1), 0.0, 0.4);
  EXPECT_NEAR(t.landmarks.P(landmarks::index_of("lip_upper_outer_l"), 1), 6.0, 0.4);
  EXPECT_NEAR(t.landmarks.P(landmarks::index_of("eye_upper_l"), 1), 10.0, 0.4);
  EXPECT_NEAR(t.landmarks.P(landmarks::index_of("eye_upper_l"), 0), -5.0, 1e-6);  // along up only
  // On flat skin nothing moves; the other points are not the texture's to move.
  EXPECT_EQ(t.moved[std::size_t(landmarks::index_of("eye_lower_r"))], 0.0);
  EXPECT_EQ(t.moved[std::size_t(landmarks::index_of("nose_tip"))], 0.0);
  EXPECT_EQ(t.refined, 3);
}

TEST(DetectLandmarks, UnknownUnitsAreSearchedFor) {
  // Person 4 at a tenth of its size, labelled mm: only a size search finds the face.
  Scan s = person4();
  s.mesh.V *= 0.1;
  s.truth.P *= 0.1;
  const geometry::MeshQuery q(s.mesh.V, s.mesh.F);
  reconstruct::DetectOptions o;
  o.estimate_scale = true;
  const auto r = reconstruct::detect_landmarks(s.mesh, q, people_model(), o, "person4 small");
  const auto [mean, worst] = errors(r.landmarks, s.truth);
  std::printf("at a tenth of the size, units unknown: %.3f mean (%.2f mm at full size), scale %.4f\n", mean, 10 * mean, r.pose.scale);
  EXPECT_NEAR(r.pose.scale, 0.1, 0.01);
  EXPECT_LT(mean, 0.25);  // 2.5 mm at full size
  // A scan with no extent has no size to find.
  Mesh flat = s.mesh;
  flat.V.setZero();
  const geometry::MeshQuery qf(flat.V, flat.F);
  EXPECT_NE(test::error_of([&] { reconstruct::detect_landmarks(flat, qf, people_model(), o, "flat.ply"); }).find("flat.ply"),
            std::string::npos);
}

// A mouth open wide (sim-dev ict-s002 surprise, jawOpen 0.49 in its truth; the scan has a hole
// between the lips): from a closed mouth the fit laid the model's lower lip on the scan's upper
// one, 30 mm off, and stretched the chin down with the shape modes (3.32 mm mean here, before
// the fit's active set left held weights out of J^T J; 1.37 after it). The candidates tried
// with the jaw open find it (DetectOptions::open_jaw): 0.88. Scored as
// tools/eval/landmark_error.py does: the points the scanner saw, against the truth snapped onto
// the scan.
TEST(DetectLandmarks, AMouthOpenWideIsFoundOpen) {
  FACERIG_REQUIRE_SHARED("ict/expressions");
  FACERIG_REQUIRE_SHARED("sim-dev/ict-s002");
  const fs::path ict = test::shared_data() / "ict", dir = test::shared_data() / "sim-dev/ict-s002";
  const reconstruct::FaceModel model = reconstruct::import_ict_model(ict, 100, {}, ict / "expressions");
  const Mesh scan = io::read_mesh(dir / "surprise.ply", {.load_texture = false});
  const geometry::MeshQuery q(scan.V, scan.F);
  const auto gt = nlohmann::json::parse(read_file(dir / "gt/surprise.landmarks.gt.json"));
  auto error_of = [&](const reconstruct::DetectResult& r) {
    double sum = 0;
    int n = 0;
    for (int i = 0; i < landmarks::kCount; ++i) {
      const std::string name(landmarks::names()[std::size_t(i)]);
      Eigen::Vector3d snapped, material;
      for (int k = 0; k < 3; ++k)
        snapped[k] = gt["landmarks_material_snapped"][name][k], material[k] = gt["landmarks_material"][name][k];
      if ((snapped - material).norm() >= 0.5) continue;  // on the scan's edge: not seen
      sum += (r.landmarks.P.row(i).transpose() - snapped).norm();
      ++n;
    }
    return sum / std::max(1, n);
  };
  int jaw = -1;
  for (std::size_t j = 0; j < model.expressions.size(); ++j)
    if (model.expressions[j].name == "jawOpen") jaw = int(model.modes.size() + j);
  ASSERT_GE(jaw, 0);
  reconstruct::DetectOptions closed;
  closed.open_jaw = 0;
  const auto before = reconstruct::detect_landmarks(scan, q, model, closed, "surprise.ply");
  const auto r = reconstruct::detect_landmarks(scan, q, model, {}, "surprise.ply");
  std::printf("ict-s002 surprise: %.2f mm mean over the seen points, jawOpen %.2f (from a closed mouth only: %.2f mm, %.2f)\n",
              error_of(r), r.coefficients[jaw], error_of(before), before.coefficients[jaw]);
  EXPECT_LT(error_of(r), 2.0) << "mm: the issue's goal";
  EXPECT_NEAR(r.coefficients[jaw], 0.49, 0.25) << "the truth's jawOpen";
  EXPECT_TRUE(reconstruct::judge_detection(r).sure);
}
