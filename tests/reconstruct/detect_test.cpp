// Automatic landmarks: a model of three sample people finds the 48 points on a fourth
// person's raw scan, also turned 30 degrees and with a hole.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>

#include "io/mesh_io.h"
#include "io/subject.h"
#include "reconstruct/detect.h"
#include "reconstruct/model.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

const reconstruct::FaceModel& people_model() {
  static const reconstruct::FaceModel m = [] {
    std::vector<Mesh> faces;
    for (unsigned seed : {1u, 2u, 3u}) faces.push_back(test::sample_rig(seed).neutral);
    return reconstruct::model_from_faces(faces, {"s1", "s2", "s3"});
  }();
  return m;
}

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

TEST(DetectLandmarks, CliWritesALandmarkFileWithConfidencesAndRefusesWhatItCannotDo) {
  const fs::path dir = test::scratch("detect-cli");
  reconstruct::write_model(dir / "model.glb", people_model());
  const fs::path scan = test::sample_subject(4) / "neutral.ply";
  const std::string base = "landmarks detect '" + scan.string() + "' --model '" + (dir / "model.glb").string() + "'";
  auto r = test::run_cli(base + " -o '" + (dir / "lm.json").string() + "' --report '" + (dir / "r.json").string() + "' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto lm = landmarks::read_landmarks(dir / "lm.json");
  EXPECT_LT(errors(lm, person4().truth).first, 2.5);
  r = test::run_cli("landmarks check '" + (dir / "lm.json").string() + "' '" + scan.string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = test::run_cli(base + " --use-texture -o '" + (dir / "t.json").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("not implemented"), std::string::npos) << r.output;
  r = test::run_cli("landmarks detect '" + scan.string() + "' --model '" + scan.string() + "' -o '" + (dir / "m.json").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir / "t.json"));
  EXPECT_FALSE(fs::exists(dir / "m.json"));
}
