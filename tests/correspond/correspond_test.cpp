// The template, Table I, and correspondence of the sample subject against its ground truth.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>

#include "core/error.h"
#include "core/files.h"
#include "correspond/correspond.h"
#include "correspond/drift.h"
#include "correspond/landmark_repair.h"
#include "geometry/mesh_query.h"
#include "io/mesh_io.h"
#include "io/subject.h"
#include "landmarks/ibug68.h"
#include "template/subdivide.h"
#include "template/template.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;

namespace {


}  // namespace

TEST(Template, IsAnAnnulusOf48Vertices74Triangles122Edges) {
  const auto& t = face_template::facerig48_template();
  EXPECT_EQ(t.F.rows(), 74);
  EXPECT_NO_THROW(face_template::validate_template(t, "built in"));
  const auto s = face_template::subdivision_step(t.F, 48);
  EXPECT_EQ(s.edges.rows(), 122);
  int boundary = 0;
  for (Eigen::Index e = 0; e < s.edges.rows(); ++e) boundary += s.edges(e, 3) < 0;
  EXPECT_EQ(boundary, 22);
  // Euler characteristic of an annulus: V - E + F = 0, from the template's own counts.
  EXPECT_EQ(s.old_vertex_count - s.edges.rows() + t.F.rows(), 0);
}

TEST(Template, BrokenTemplatesAreRefused) {
  const auto& t = face_template::facerig48_template();
  face_template::Template bad = t;
  std::swap(bad.F(0, 0), bad.F(0, 1));  // one triangle turned over
  EXPECT_NE(error_of([&] { face_template::validate_template(bad, "t.json"); }).find("t.json"), std::string::npos);
  bad = t;
  bad.F.conservativeResize(73, 3);
  EXPECT_NE(error_of([&] { face_template::validate_template(bad, "t.json"); }).find("73 triangles"), std::string::npos);
}

TEST(Template, SubdivisionCountsAreThePapersTableI) {
  const auto counts = face_template::subdivision_counts(face_template::facerig48_template().F, 48, "llLL");
  ASSERT_EQ(counts.size(), 4u);
  EXPECT_EQ(counts[0], (std::array<int, 2>{170, 296}));
  EXPECT_EQ(counts[1], (std::array<int, 2>{636, 1184}));
  EXPECT_EQ(counts[2], (std::array<int, 2>{2456, 4736}));
  EXPECT_EQ(counts[3], (std::array<int, 2>{9648, 18944}));
}

TEST(Template, NoTriangleFlipsOnTheSampleFace) {
  const io::Subject s = io::read_subject(test::sample_subject());
  const io::Capture c = io::load_capture(s, s.captures[0]);
  const auto& t = face_template::facerig48_template();
  const Eigen::Vector3d x = (c.landmarks[34] - c.landmarks[28]).transpose();  // eye_outer_l - eye_outer_r
  const Eigen::Vector3d y = (c.landmarks[36] - c.landmarks[4]).transpose();   // nose_bridge - chin
  const Eigen::Vector3d z = x.cross(y).normalized();
  for (Eigen::Index f = 0; f < t.F.rows(); ++f) {
    const Eigen::Vector3d a = c.landmarks[t.F(f, 0)].transpose(), b = c.landmarks[t.F(f, 1)].transpose(),
                          d = c.landmarks[t.F(f, 2)].transpose();
    EXPECT_GT((b - a).cross(d - a).normalized().dot(z), 0.0) << "triangle " << f;
  }
}

class CorrespondSample : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    subject_ = new io::Subject(io::read_subject(test::sample_subject()));
    results_ = new std::map<std::string, correspond::CorrespondResult>();
    for (const auto& e : subject_->captures) {
      const io::Capture c = io::load_capture(*subject_, e);
      (*results_)[e.name] = correspond::correspond(c.mesh, c.landmarks, {}, e.name);
    }
  }
  static void TearDownTestSuite() {
    delete subject_;
    delete results_;
  }
  static io::Subject* subject_;
  static std::map<std::string, correspond::CorrespondResult>* results_;
};
io::Subject* CorrespondSample::subject_ = nullptr;
std::map<std::string, correspond::CorrespondResult>* CorrespondSample::results_ = nullptr;

TEST_F(CorrespondSample, GivesTemplateTopologyPinnedLandmarksAndTinyResidual) {
  for (const auto& [name, r] : *results_) {
    EXPECT_EQ(r.mesh.V.rows(), 9648) << name;
    EXPECT_EQ(r.mesh.F.rows(), 18944) << name;
    EXPECT_TRUE(r.mesh.F == results_->at("neutral").mesh.F) << name;
    EXPECT_EQ(r.landmark_residual_max, 0.0) << name;
    EXPECT_LT(r.residual.mean, 0.05) << name;  // mm
    EXPECT_LT(r.residual.p95, 0.2) << name;
    ASSERT_EQ(r.steps.size(), 4u);
    EXPECT_LT(r.steps.back().flipped, 20) << name;
    EXPECT_LT(r.steps.back().missed, 9648 / 20) << name;
    EXPECT_TRUE(r.mesh.has_per_vertex_uv());
    EXPECT_FALSE(r.mesh.texture.empty() && name == "neutral");
  }
}

TEST_F(CorrespondSample, DriftAgainstGroundTruthIsSmall) {
  // Vertex i of the neutral result marks a point of the skin: locate it on the neutral
  // ground truth, follow it to each expression's ground truth, compare with vertex i there.
  const fs::path gt = test::sample_subject() / "gt";
  const Mesh gt_neutral = io::read_mesh(gt / "neutral.gt.obj", {.load_texture = false});
  const Eigen::MatrixXd& N = results_->at("neutral").mesh.V;
  for (const auto& [name, r] : *results_) {
    const Mesh g = io::read_mesh(gt / (name + ".gt.obj"), {.load_texture = false});
    const auto d = correspond::correspondence_drift(N, r.mesh.V, gt_neutral, g);
    std::printf("drift %-9s mean %.2f mm  p95 %.2f mm  (%d vertices)\n", name.c_str(), d.mean, d.p95, d.vertices);
    EXPECT_GT(d.vertices, 9000) << name;
    if (name == "neutral") {
      EXPECT_LT(d.mean, 0.3);  // landmark noise and scanner noise only
      continue;
    }
    EXPECT_LT(d.mean, 2.0) << name;
    EXPECT_LT(d.p95, 5.0) << name;
  }
}

TEST(Correspond, BadLandmarksAreRefusedNamingThePoints) {
  const io::Subject s = io::read_subject(test::sample_subject());
  const io::Capture c = io::load_capture(s, s.captures[0]);
  landmarks::Landmarks off = c.landmarks;
  off.P(landmarks::index_of("cheek_l"), 2) += 30;
  EXPECT_NE(error_of([&] { correspond::correspond(c.mesh, off, {}, "scan.ply"); }).find("'cheek_l'"), std::string::npos);
  // Left and right swapped: the template folds over.
  landmarks::Landmarks swapped = c.landmarks;
  for (auto [a, b] : {std::pair{"eye_outer_r", "eye_outer_l"}, {"mouth_corner_r", "mouth_corner_l"},
                      {"cheek_r", "cheek_l"}, {"contour_r3", "contour_l3"}})
    swapped.P.row(landmarks::index_of(a)).swap(swapped.P.row(landmarks::index_of(b)));
  const std::string e = error_of([&] { correspond::correspond(c.mesh, swapped, {}, "scan.ply"); });
  EXPECT_NE(e.find("fold"), std::string::npos) << e;
  EXPECT_NE(error_of([&] { correspond::correspond(c.mesh, c.landmarks, {.steps = "lx"}, "scan.ply"); }).find("'x'"),
            std::string::npos);
}

TEST(Correspond, AScanThatDoesNotCoverTheTemplateWarns) {
  const io::Subject s = io::read_subject(test::sample_subject());
  io::Capture c = io::load_capture(s, s.captures[0]);
  // Keep only triangles near the landmarks: most of the face becomes a hole.
  const geometry::MeshQuery full(c.mesh.V, c.mesh.F);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index f = 0; f < c.mesh.F.rows(); ++f) {
    const Eigen::RowVector3d p = c.mesh.V.row(c.mesh.F(f, 0));
    double best = 1e9;
    for (int i = 0; i < 48; ++i) best = std::min(best, (p - c.landmarks.P.row(i)).norm());
    if (best < 6) keep.push_back(f);
  }
  Mesh cropped = c.mesh;
  cropped.F.resize(Eigen::Index(keep.size()), 3);
  for (std::size_t k = 0; k < keep.size(); ++k) cropped.F.row(Eigen::Index(k)) = c.mesh.F.row(keep[k]);
  cropped.FTC = cropped.F;
  const auto r = correspond::correspond(cropped, c.landmarks, {}, "cropped.ply");
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("cover"), std::string::npos);
  EXPECT_NE(r.warnings[0].find("Most lie near"), std::string::npos) << r.warnings[0];
}

TEST(CorrespondCli, SubjectFolderWritesEveryCaptureAndAReport) {
  const fs::path out = test::scratch("correspond_cli");
  const auto r = test::run_cli("correspond --quiet --subject '" + test::sample_subject().string() + "' -o '" +
                               out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* e : {"neutral", "joy", "sadness", "fear", "anger", "surprise", "disgust"}) {
    const Mesh m = io::read_mesh(out / (std::string(e) + ".ply"));
    EXPECT_EQ(m.V.rows(), 9648) << e;
    EXPECT_FALSE(m.texture.empty()) << e;
  }
  const auto report = nlohmann::json::parse(read_file(out / "report.json"));
  // The neutral is subdivided and projected in four steps; the expressions are tracked from it.
  EXPECT_EQ(report["captures"]["neutral"]["steps"].size(), 4u);
  EXPECT_EQ(report["captures"]["neutral"]["steps"][3]["vertices"], 9648);
  EXPECT_EQ(report["captures"]["joy"]["vertices"], 9648);
  EXPECT_TRUE(report["captures"]["joy"].contains("tracked_from_neutral"));
  const auto bad = test::run_cli("correspond '" + (test::sample_subject() / "joy.ply").string() + "' -o '" +
                                 (out / "x.ply").string() + "'");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--landmarks"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "x.ply"));
}

TEST(CorrespondShared, SimDevSubjectCorrespondsWithSmallResidual) {
  FACERIG_REQUIRE_SHARED("sim-dev/ict-s001");
  const io::Subject s = io::read_subject(test::shared_data() / "sim-dev/ict-s001");
  for (const char* name : {"neutral", "surprise"}) {
    const io::Capture c = io::load_capture(s, *s.find(name));
    const auto r = correspond::correspond(c.mesh, c.landmarks, {}, name);
    EXPECT_EQ(r.mesh.V.rows(), 9648);
    EXPECT_LT(r.residual.mean, 0.2) << name;
  }
}

TEST(LandmarkRepair, ContourPointsClickedOnTheScanEdgeArePredictedFromTheNeutral) {
  const io::Subject s = io::read_subject(test::sample_subject());
  const io::Capture neutral = io::load_capture(s, *s.find("neutral"));
  io::Capture joy = io::load_capture(s, *s.find("joy"));
  const auto truth = landmarks::parse_landmarks(read_file(test::sample_subject() / "gt/joy.landmarks.gt.json"), "gt");
  const geometry::MeshQuery q(joy.mesh.V, joy.mesh.F);
  // Given landmarks well inside the scan are left alone.
  landmarks::Landmarks untouched = joy.landmarks;
  EXPECT_TRUE(correspond::repair_edge_landmarks(neutral.landmarks, untouched, q).replaced.empty());
  EXPECT_TRUE(untouched.P == joy.landmarks.P);
  // Move contour_l2 onto the scan's edge, as an annotator would where the scanner saw nothing.
  const int k = landmarks::index_of("contour_l2");
  Eigen::Index edge_vertex = 0;
  (joy.mesh.V.col(0)).maxCoeff(&edge_vertex);  // the scan's outermost vertex on the subject's left
  landmarks::Landmarks clicked = joy.landmarks;
  clicked.P.row(k) = joy.mesh.V.row(edge_vertex);
  const double before = (clicked.P.row(k) - truth.P.row(k)).norm();
  const auto fix = correspond::repair_edge_landmarks(neutral.landmarks, clicked, q);
  ASSERT_EQ(fix.replaced.size(), 1u);
  EXPECT_EQ(fix.replaced[0], k);
  const double after = (clicked.P.row(k) - truth.P.row(k)).norm();
  EXPECT_GT(before, 5.0);
  EXPECT_LT(after, 3.0) << "before " << before;
  EXPECT_LT(fix.rigid_rms, 3.0);
}

TEST(CorrespondShared, FlameScanWithItsJawLineFilledFromIct) {
  // The flame scan gives iBUG 18..68; the jaw line comes from the ICT neutral's 68 points.
  FACERIG_REQUIRE_SHARED("scans/flame-scan");
  FACERIG_REQUIRE_SHARED("ict");
  const fs::path ict = test::shared_data() / "ict";
  const Mesh ict_mesh = io::read_mesh(ict / "generic_neutral_mesh.obj", {.load_texture = false});
  landmarks::Ibug68 reference;
  std::ifstream ids(ict / "ict_multipie68_landmark_vertex_indices.txt");
  std::string line;
  int k = 0;
  while (std::getline(ids, line))
    if (!line.empty() && line[0] != '#') reference.points[k++] = ict_mesh.V.row(std::stoi(line)).transpose();
  ASSERT_EQ(k, 68);
  const fs::path dir = test::shared_data() / "scans/flame-scan";
  const Mesh scan = io::read_mesh(dir / "scan.obj");
  const geometry::MeshQuery q(scan.V, scan.F);
  landmarks::Ibug68 ib = landmarks::read_ibug68(dir / "scan_lmks_51.txt");
  const auto filled = landmarks::fill_missing_ibug68(ib, reference, q, "flame");
  EXPECT_EQ(filled.size(), 17u);
  const auto conv = landmarks::landmarks_from_ibug68(ib, q, "flame");
  const auto r = correspond::correspond(scan, q, conv.landmarks, {}, "flame");
  EXPECT_EQ(r.mesh.V.rows(), 9648);
  const double h = landmarks::face_size(conv.landmarks);
  EXPECT_GT(h, 0.09);  // metres
  EXPECT_LT(h, 0.15);
  EXPECT_LT(r.residual.mean, 1e-3 * h);
  EXPECT_LT(r.steps.back().missed, 9648 / 50);
  EXPECT_LT(r.steps.back().flipped, 30);
}
