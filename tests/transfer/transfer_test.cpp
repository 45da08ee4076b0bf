// Transfer: exact on the base itself and on a scaled, rotated copy (both methods); a raw
// scan goes through correspondence and keeps its texture; a rig keeps its own shapes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "io/mesh_io.h"
#include "rig/build.h"
#include "rig/rig.h"
#include "test_support.h"
#include "transfer/transfer.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;

using facerig::test::worst;

TEST(Transfer, OntoTheBaseItselfGivesTheBaseShapes) {
  const rig::Rig& b = test::sample_rig();
  for (auto m : {transfer::Method::bbox, transfer::Method::deformation}) {
    const auto t = transfer::transfer_shapes(b, b.neutral, m);
    ASSERT_EQ(t.shapes.size(), b.shapes.size());
    for (std::size_t k = 0; k < b.shapes.size(); ++k) {
      EXPECT_EQ(t.shapes[k].name, b.shapes[k].name);
      EXPECT_LT(worst(t.shapes[k].D, b.shapes[k].D), 1e-6) << int(m) << " " << b.shapes[k].name;
    }
  }
}

TEST(Transfer, OntoAScaledRotatedCopyGivesScaledRotatedShapes) {
  const rig::Rig& b = test::sample_rig();
  const double s = 1.3;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.6, Eigen::Vector3d(0.2, 1, -0.3).normalized()).toRotationMatrix();
  Mesh copy = b.neutral;
  copy.V = ((s * b.neutral.V * R.transpose()).rowwise() + Eigen::RowVector3d(100, -20, 7));
  for (auto m : {transfer::Method::bbox, transfer::Method::deformation}) {
    const auto t = transfer::transfer_shapes(b, copy, m);
    for (std::size_t k = 0; k < b.shapes.size(); ++k)
      EXPECT_LT(worst(t.shapes[k].D, s * b.shapes[k].D * R.transpose()), 1e-6) << int(m) << " " << b.shapes[k].name;
  }
  // Units: the same copy in cm gets its shapes in cm.
  copy.V /= 10;
  copy.units = "cm";
  const auto t = transfer::transfer_shapes(b, copy, transfer::Method::deformation);
  EXPECT_LT(worst(t.shapes[0].D, s * b.shapes[0].D * R.transpose() / 10), 1e-7);
}

TEST(Transfer, DeformationLeavesStillWhatTheShapeDoesNotMove) {
  // A shape that moves only the lower face: the forehead of another face stays put.
  rig::Rig b = test::sample_rig();
  MorphTarget jaw{"jaw", Eigen::MatrixXd::Zero(b.neutral.V.rows(), 3)};
  const double chin_y = b.neutral.V.col(1).minCoeff();
  for (Eigen::Index i = 0; i < jaw.D.rows(); ++i)
    if (b.neutral.V(i, 1) < chin_y + 30) jaw.D(i, 1) = -0.1 * (chin_y + 30 - b.neutral.V(i, 1));
  b.shapes = {jaw};
  Mesh other = b.neutral;
  other.V.col(0) *= 1.15;  // a wider face
  const auto t = transfer::transfer_shapes(b, other, transfer::Method::deformation);
  double top = 0;
  for (Eigen::Index i = 0; i < other.V.rows(); ++i)
    if (b.neutral.V(i, 1) > chin_y + 80) top = std::max(top, t.shapes[0].D.row(i).norm());
  EXPECT_LT(top, 0.05);  // mm
  EXPECT_GT(t.shapes[0].D.rowwise().norm().maxCoeff(), 2.0);
}

TEST(TransferCli, ScanWithLandmarksAndRigTargets) {
  const fs::path dir = test::scratch("transfer_cli");
  rig::write_rig(dir / "base.glb", test::sample_rig());
  const fs::path subject = test::sample_subject();
  auto q = [&](const fs::path& f) { return std::string("'").append(f.string()).append("'"); };
  auto r = test::run_cli("transfer " + q(dir / "base.glb") + " --to " + q(subject / "neutral.ply") + " --landmarks " +
                         q(subject / "neutral.landmarks.json") + " -o " + q(dir / "out.glb") + " --report " +
                         q(dir / "r.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const rig::Rig out = rig::read_rig(dir / "out.glb");
  EXPECT_EQ(out.neutral.V.rows(), 9648);
  EXPECT_EQ(out.shapes.size(), test::sample_rig().shapes.size());
  EXPECT_FALSE(out.neutral.texture.empty());  // the scan's own texture
  // A rig target keeps its shapes and gains the others: give it one of its own.
  rig::Rig own;
  own.neutral = test::sample_rig().neutral;
  own.shapes = {{"joy", Eigen::MatrixXd::Constant(9648, 3, 1.0)}};
  rig::write_rig(dir / "own.glb", own);
  r = test::run_cli("transfer " + q(dir / "base.glb") + " --to " + q(dir / "own.glb") + " --method bbox -o " +
                    q(dir / "own-plus.glb"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const rig::Rig plus = rig::read_rig(dir / "own-plus.glb");
  EXPECT_EQ(plus.shapes.size(), test::sample_rig().shapes.size());
  EXPECT_NEAR(plus.find("joy")->D(0, 0), 1.0, 1e-5);  // its own joy kept
  // Errors: a mesh of another topology without landmarks; an unknown method.
  io::write_mesh(dir / "grid.ply", test::grid_mesh());
  r = test::run_cli("transfer " + q(dir / "base.glb") + " --to " + q(dir / "grid.ply") + " -o " + q(dir / "x.glb"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--landmarks"), std::string::npos) << r.output;
  r = test::run_cli("transfer " + q(dir / "base.glb") + " --to " + q(dir / "own.glb") + " --method magic -o " +
                    q(dir / "x.glb"));
  EXPECT_NE(r.output.find("deformation, bbox or none"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.glb"));
}
