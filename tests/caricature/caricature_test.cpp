// Average faces and caricatures: F = 1 gives the face, F = 0 the average, distances to the
// average scale by F; averaging one face returns it; mismatched topologies are refused.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Geometry>
#include <map>

#include "caricature/average.h"
#include "caricature/caricature.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "render/sheet.h"
#include "rig/build.h"
#include "rig/rig.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;
using facerig::test::worst;

namespace {
Mesh moved(const Mesh& m) {  // the same face turned 20 degrees and moved: alignment must undo it
  Mesh out = m;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.35, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  out.V = (m.V * R.transpose()).rowwise() + Eigen::RowVector3d(12, -30, 5);
  return out;
}
}  // namespace

TEST(Caricature, AveragingOneFaceReturnsIt) {
  const Mesh& face = test::sample_rig(1).neutral;
  const auto avg = caricature::average_faces({face}, {"one"});
  EXPECT_LT(worst(avg.mesh.V, face.V), 1e-9);
  EXPECT_TRUE(avg.deviations.empty());
  EXPECT_EQ(avg.mesh.F, face.F);
}

TEST(Caricature, AverageOfAFaceAndItsMovedCopyIsTheFaceWithItsTexture) {
  const Mesh& face = test::sample_rig(1).neutral;
  caricature::AverageOptions o;
  o.texture_size = 256;
  const auto avg = caricature::average_faces({face, moved(face)}, {"a", "b"}, o);
  EXPECT_LT(worst(avg.mesh.V, face.V), 1e-6);  // the copy aligns back exactly
  EXPECT_EQ(avg.report["textured_faces"], 2);
  ASSERT_FALSE(avg.mesh.texture.empty());
  // The mean texture is the face's own colours: skin, not the grey of uncovered texels.
  const auto* centre = avg.mesh.texture.at(128, 128);
  EXPECT_GT(int(centre[0]), int(centre[2]) + 20) << int(centre[0]) << " " << int(centre[2]);
}

TEST(Caricature, FactorOneIsTheFaceZeroTheAverageAndDistancesScale) {
  const Mesh& a = test::sample_rig(1).neutral;
  const Mesh& b = test::sample_rig(2).neutral;
  const Mesh c = test::sample_rig(3).neutral;
  const auto avg = caricature::average_faces({a, b, c}, {"s1", "s2", "s3"});
  ASSERT_EQ(avg.deviations.size(), 2u);  // three faces: two components
  const Mesh face = moved(b);            // in its own frame
  for (bool scale : {false, true}) {
    caricature::CaricatureOptions o;
    o.with_scale = scale;
    o.factor = 1;
    EXPECT_LT(worst(caricature::caricature(face, avg.mesh, o), face.V), 1e-6);
    o.factor = 0;
    const Eigen::MatrixXd at_face = caricature::caricature(face, avg.mesh, o);
    // F = 0: the average itself, only moved (and scaled) onto the face.
    const auto T = align::weighted_procrustes(at_face, avg.mesh.V, {}, true);
    EXPECT_LT(worst(T.apply(at_face), avg.mesh.V), 1e-6);
    for (double f : {0.5, 1.8}) {
      o.factor = f;
      const Eigen::MatrixXd out = caricature::caricature(face, avg.mesh, o);
      const Eigen::VectorXd before = (face.V - at_face).rowwise().norm(), after = (out - at_face).rowwise().norm();
      EXPECT_LT((after - f * before).cwiseAbs().maxCoeff(), 1e-6) << f;
      // The same as the definition worked in the average's frame: T^-1 (A + F (T P - A)).
      const auto Tf = align::weighted_procrustes(face.V, avg.mesh.V, {}, scale);
      const Eigen::MatrixXd in_average = avg.mesh.V + f * (Tf.apply(face.V) - avg.mesh.V);
      const Eigen::MatrixXd direct = Tf.inverse().apply(in_average);
      EXPECT_LT(worst(out, direct), 1e-6) << f;
    }
    EXPECT_LT(worst(caricature::average_in_face_frame(face, avg.mesh, scale), at_face), 1e-9);
    o.pca = true;
    o.factor = 1;
    EXPECT_LT(worst(caricature::caricature(face, avg.mesh, o), face.V), 1e-6);
    o.factor = 1.5;
    EXPECT_GT(worst(caricature::caricature(face, avg.mesh, o), face.V), 0.5);
  }
}

TEST(Caricature, SmoothExaggeratesTheShapeAndKeepsTheDetailAsItIs) {
  const Mesh& a = test::sample_rig(1).neutral;
  const Mesh& b = test::sample_rig(2).neutral;
  const auto avg = caricature::average_faces({a, b}, {"s1", "s2"});
  Mesh rough = b;  // b with a 0.2 mm detail on every vertex (as pores, or correspondence noise)
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.2);
  for (Eigen::Index i = 0; i < rough.V.rows(); ++i)
    for (int c = 0; c < 3; ++c) rough.V(i, c) += noise(rng);
  const double detail = (rough.V - b.V).norm();
  for (double mu : {0.0, 30.0}) {
    caricature::CaricatureOptions o;
    o.factor = 2;
    o.smooth = mu;
    // The detail comes out doubled without smoothing, about as it went in with it.
    const double out = (caricature::caricature(rough, avg.mesh, o) - caricature::caricature(b, avg.mesh, o)).norm() / detail;
    if (mu == 0) EXPECT_NEAR(out, 2.0, 0.02) << mu;
    else EXPECT_LT(out, 1.15) << mu;
    // P + (F - 1) E, whatever the smoothing.
    EXPECT_LT(worst(caricature::caricature(b, avg.mesh, o), b.V + caricature::caricature_direction(b, avg.mesh, o)), 1e-9);
    o.factor = 1;
    EXPECT_LT(worst(caricature::caricature(b, avg.mesh, o), b.V), 1e-12);
  }
}

TEST(Caricature, MismatchedTopologiesAndBadFactorsAreClearErrors) {
  const Mesh& a = test::sample_rig(1).neutral;
  const Mesh grid = test::grid_mesh();
  const auto e = error_of([&] { caricature::average_faces({a, grid}, {"s1", "grid"}); });
  EXPECT_NE(e.find("grid"), std::string::npos) << e;
  EXPECT_NE(e.find("correspondence"), std::string::npos) << e;
  EXPECT_NE(error_of([&] { caricature::caricature(grid, a, {}); }).find("vertices"), std::string::npos);
  caricature::CaricatureOptions bad;
  bad.factor = -1;
  EXPECT_NE(error_of([&] { caricature::caricature(a, a, bad); }).find("factor"), std::string::npos);
  bad.factor = 2;
  bad.pca = true;
  EXPECT_NE(error_of([&] { caricature::caricature(a, a, bad); }).find("principal components"), std::string::npos);
}

TEST(CaricatureCli, AverageThenCaricatureKeepsTheRigAndDrawsTheSheet) {
  const fs::path dir = test::scratch("caricature_cli");
  rig::write_rig(dir / "s1.glb", test::sample_rig(1));
  rig::write_rig(dir / "s2.glb", test::sample_rig(2));
  io::write_mesh(dir / "s3.ply", test::sample_rig(3).neutral);
  auto q = [&](const std::string& f) { return std::string("'").append((dir / f).string()).append("'"); };
  auto r = test::run_cli("average " + q("s1.glb") + " " + q("s2.glb") + " " + q("s3.ply") + " --texture-size 128 -o " +
                         q("avg.glb") + " --report " + q("avg.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Mesh avg = io::read_mesh(dir / "avg.glb");
  EXPECT_EQ(avg.V.rows(), 9648);
  EXPECT_EQ(avg.targets.size(), 2u);  // pc1, pc2
  r = test::run_cli("caricature " + q("s2.glb") + " --average " + q("avg.glb") + " --factor 1.6 -o " + q("car.glb"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const rig::Rig car = rig::read_rig(dir / "car.glb");
  EXPECT_EQ(car.shapes.size(), test::sample_rig(2).shapes.size());  // a rig stays a rig
  EXPECT_GT(worst(car.neutral.V, test::sample_rig(2).neutral.V), 0.5);
  r = test::run_cli("render " + q("s2.glb") + " --sheet caricature --average " + q("avg.glb") +
                    " --pca --size 100x120 -o " + q("sheet.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Image sheet = read_image(dir / "sheet.png");
  EXPECT_GT(sheet.width, 300);   // three columns of 100
  EXPECT_GT(sheet.height, 240);  // two rows of 120
  // A mesh of another topology is refused, naming it; nothing is written.
  io::write_mesh(dir / "grid.ply", test::grid_mesh());
  r = test::run_cli("caricature " + q("grid.ply") + " --average " + q("avg.glb") + " -o " + q("bad.glb"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("grid.ply"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad.glb"));
  r = test::run_cli("average " + q("s1.glb") + " " + q("grid.ply") + " -o " + q("bad.glb"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("grid"), std::string::npos) << r.output;
}
