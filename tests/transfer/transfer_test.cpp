// Transfer: exact on the base itself and on a scaled, rotated copy (both methods, with the
// base's shapes as they are and low-passed); the base's noise does not reach the result; the
// anchor's size per axis (bbox) or uniform; a raw
// scan goes through correspondence and keeps its texture; a rig keeps its own shapes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>

#include "core/error.h"
#include "geometry/laplacian.h"
#include "geometry/smooth_field.h"
#include "io/mesh_io.h"
#include "rig/build.h"
#include "rig/rig.h"
#include "test_support.h"
#include "transfer/transfer.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;

using facerig::test::worst;

// The base's shapes as the transfer sees them: low-passed with the options' strength.
std::vector<Eigen::MatrixXd> smoothed_shapes(const rig::Rig& b, double mu) {
  geometry::SmoothFieldData pre;
  geometry::smooth_field_precomputation(b.neutral.F, b.neutral.V.rows(), mu, pre);
  std::vector<Eigen::MatrixXd> out;
  for (const auto& s : b.shapes) out.push_back(geometry::smooth_field(pre, s.D));
  return out;
}

TEST(Transfer, OntoTheBaseItselfGivesTheBaseShapes) {
  const rig::Rig& b = test::sample_rig();
  for (double mu : {0.0, transfer::TransferOptions{}.smoothing}) {
    const auto want = smoothed_shapes(b, mu);
    for (auto m : {transfer::Method::bbox, transfer::Method::deformation}) {
      const auto t = transfer::transfer_shapes(b, b.neutral, {m, mu});
      ASSERT_EQ(t.shapes.size(), b.shapes.size());
      for (std::size_t k = 0; k < b.shapes.size(); ++k) {
        EXPECT_EQ(t.shapes[k].name, b.shapes[k].name);
        EXPECT_LT(worst(t.shapes[k].D, want[k]), 1e-6) << int(m) << " mu " << mu << " " << b.shapes[k].name;
      }
    }
  }
}

TEST(Transfer, OntoAScaledRotatedCopyGivesScaledRotatedShapes) {
  const rig::Rig& b = test::sample_rig();
  const double s = 1.3;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.6, Eigen::Vector3d(0.2, 1, -0.3).normalized()).toRotationMatrix();
  Mesh copy = b.neutral;
  copy.V = ((s * b.neutral.V * R.transpose()).rowwise() + Eigen::RowVector3d(100, -20, 7));
  for (double mu : {0.0, transfer::TransferOptions{}.smoothing}) {
    const auto want = smoothed_shapes(b, mu);
    for (auto m : {transfer::Method::bbox, transfer::Method::deformation}) {
      const auto t = transfer::transfer_shapes(b, copy, {m, mu});
      for (std::size_t k = 0; k < b.shapes.size(); ++k)
        EXPECT_LT(worst(t.shapes[k].D, s * want[k] * R.transpose()), 1e-6) << int(m) << " mu " << mu << " " << b.shapes[k].name;
    }
  }
  // Units: the same copy in cm gets its shapes in cm.
  copy.V /= 10;
  copy.units = "cm";
  const auto t = transfer::transfer_shapes(b, copy, transfer::Method::deformation);
  EXPECT_LT(worst(t.shapes[0].D, s * smoothed_shapes(b, transfer::TransferOptions{}.smoothing)[0] * R.transpose() / 10), 1e-7);
}

TEST(Transfer, TheBasesNoiseDoesNotReachTheResult) {
  // The sample rig's shapes with 0.3 mm of noise per axis at every vertex (a capture's range
  // noise), moved onto a wider face: with the default smoothing the result is the clean shapes'
  // transfer to well under the noise, and as smooth as they are; without it the noise comes along.
  rig::Rig noisy = test::sample_rig();
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.3);
  for (auto& s : noisy.shapes)
    for (Eigen::Index i = 0; i < s.D.size(); ++i) s.D.data()[i] += noise(rng);
  Mesh other = noisy.neutral;
  other.V.col(0) *= 1.15;
  const auto clean = transfer::transfer_shapes(test::sample_rig(), other, {transfer::Method::deformation, 0});
  const auto raw = transfer::transfer_shapes(noisy, other, {transfer::Method::deformation, 0});
  const auto smooth = transfer::transfer_shapes(noisy, other, transfer::Method::deformation);
  const auto L = geometry::uniform_laplacian(other.F, other.V.rows());
  for (std::size_t k = 0; k < clean.shapes.size(); ++k) {
    const double err_raw = (raw.shapes[k].D - clean.shapes[k].D).rowwise().norm().mean();
    const double err = (smooth.shapes[k].D - clean.shapes[k].D).rowwise().norm().mean();
    const double r_clean = geometry::laplacian_norms(L, clean.shapes[k].D).mean();
    const double r = geometry::laplacian_norms(L, smooth.shapes[k].D).mean();
    EXPECT_GT(err_raw, 0.3) << clean.shapes[k].name;
    EXPECT_LT(err, 0.2) << clean.shapes[k].name << " (noise 0.52 mm per vertex, raw transfer off by " << err_raw << ")";
    EXPECT_LT(r, 1.5 * r_clean + 0.01) << clean.shapes[k].name;
    // The report says it.
    EXPECT_NEAR(smooth.report["roughness_mm"][clean.shapes[k].name]["transferred"].get<double>(), r, 1e-9);
  }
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

TEST(Transfer, TheAnchorScalesEachAxisByTheBoundingBoxes) {
  // A shape that moves every vertex alike (1, 2, 3) mm has no deformation gradient, so the anchor
  // alone decides its size: onto a face 1.2x as wide, per axis (bbox) it becomes (1.2, 2, 3), the
  // paper's scaling; with one ratio of the centroid sizes (uniform) every axis grows alike.
  rig::Rig b = test::sample_rig();
  b.shapes = {{"move", Eigen::MatrixXd::Zero(b.neutral.V.rows(), 3).rowwise() + Eigen::RowVector3d(1, 2, 3)}};
  Mesh wide = b.neutral;
  wide.V.col(0) *= 1.2;
  transfer::TransferOptions o;
  const auto per_axis = transfer::transfer_shapes(b, wide, o);
  const Eigen::RowVector3d d = per_axis.shapes[0].D.colwise().mean();
  EXPECT_NEAR(d[0], 1.2, 0.01);
  EXPECT_NEAR(d[1], 2.0, 0.01);
  EXPECT_NEAR(d[2], 3.0, 0.01);
  EXPECT_LT((per_axis.shapes[0].D.rowwise() - d).rowwise().norm().maxCoeff(), 0.01);  // still one translation
  EXPECT_EQ(per_axis.report["anchor_scale"]["kind"], "bbox");
  o.anchor_scale = transfer::TransferOptions::AnchorScale::uniform;
  const Eigen::RowVector3d u = transfer::transfer_shapes(b, wide, o).shapes[0].D.colwise().mean();
  const double s = u[1] / 2.0;
  EXPECT_GT(s, 1.03);  // the centroid sizes' ratio of a face 1.2x as wide
  EXPECT_NEAR(u[0], s, 0.01);
  EXPECT_NEAR(u[2], 3 * s, 0.01);
  EXPECT_THROW(transfer::parse_anchor_scale("per-axis"), Error);
  for (auto k : {transfer::TransferOptions::AnchorScale::bbox, transfer::TransferOptions::AnchorScale::uniform})
    EXPECT_EQ(transfer::parse_anchor_scale(transfer::anchor_scale_name(k)), k);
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
  EXPECT_NE(r.output.find("deformation, bbox, copy or none"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.glb"));
}
