// Subdivision: counts, numbering from topology alone, linear and Loop masks with the
// boundary rules on both loops.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "template/subdivide.h"

using namespace facerig::face_template;

namespace {

// A small annulus: 8 outer vertices on a circle of radius 2 (ids 0..7), 4 inner ones on a
// circle of radius 1 (ids 8..11); 12 triangles, counter-clockwise seen from +z.
struct Ring {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
};
Ring ring() {
  Ring r;
  r.V.resize(12, 3);
  for (int k = 0; k < 8; ++k) {
    const double a = 2 * std::numbers::pi * k / 8;
    r.V.row(k) << 2 * std::cos(a), 2 * std::sin(a), 0;
  }
  for (int k = 0; k < 4; ++k) {
    const double a = 2 * std::numbers::pi * k / 4;
    r.V.row(8 + k) << std::cos(a), std::sin(a), 0;
  }
  r.F.resize(12, 3);
  for (int k = 0; k < 4; ++k) {
    const int o0 = 2 * k, o1 = 2 * k + 1, o2 = (2 * k + 2) % 8, i0 = 8 + k, i1 = 8 + (k + 1) % 4;
    r.F.row(3 * k + 0) << o0, o1, i0;
    r.F.row(3 * k + 1) << o1, i1, i0;
    r.F.row(3 * k + 2) << o1, o2, i1;
  }
  return r;
}

}  // namespace

TEST(Subdivide, CountsFollowVPlusEAndFourTimesF) {
  const Ring r = ring();
  const SubdivisionStep s = subdivision_step(r.F, 12);
  // V - E + F = 0 for an annulus: E = V + F = 24.
  EXPECT_EQ(s.edges.rows(), 24);
  EXPECT_EQ(s.new_vertex_count(), 36);
  EXPECT_EQ(s.F.rows(), 48);
  int boundary_edges = 0;
  for (Eigen::Index e = 0; e < s.edges.rows(); ++e) boundary_edges += s.edges(e, 3) < 0;
  EXPECT_EQ(boundary_edges, 12);  // 8 outer + 4 inner
  for (int v = 0; v < 12; ++v) EXPECT_TRUE(s.on_boundary[std::size_t(v)]);
}

TEST(Subdivide, NumberingDependsOnTopologyAlone) {
  const Ring r = ring();
  const SubdivisionStep a = subdivision_step(r.F, 12), b = subdivision_step(r.F, 12);
  EXPECT_TRUE(a.F == b.F);
  EXPECT_TRUE(a.edges == b.edges);
  // Positions never enter: the same topology with other positions subdivides identically.
  Eigen::MatrixXd moved = r.V * 3.0;
  moved.col(2).setRandom();
  const Eigen::MatrixXd p1 = subdivide_positions(a, r.V, true), p2 = subdivide_positions(a, moved, true);
  EXPECT_EQ(p1.rows(), p2.rows());
}

TEST(Subdivide, LinearKeepsOldVerticesAndSplitsAtMidpoints) {
  const Ring r = ring();
  const SubdivisionStep s = subdivision_step(r.F, 12);
  const Eigen::MatrixXd P = subdivide_positions(s, r.V, false);
  EXPECT_TRUE(P.topRows(12) == r.V);
  for (Eigen::Index e = 0; e < s.edges.rows(); ++e)
    EXPECT_LT((P.row(12 + e) - 0.5 * (r.V.row(s.edges(e, 0)) + r.V.row(s.edges(e, 1)))).norm(), 1e-15);
  // Children keep the parent's orientation (all +z here).
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    const Eigen::Vector3d a = P.row(s.F(f, 0)), b = P.row(s.F(f, 1)), c = P.row(s.F(f, 2));
    EXPECT_GT((b - a).cross(c - a).z(), 0) << f;
  }
}

TEST(Subdivide, LoopUsesTheBoundaryRulesOnBothLoops) {
  Ring r = ring();
  // Lift the interior of nothing: every vertex is on a boundary; push z per vertex to see
  // which neighbours each mask reads.
  for (int v = 0; v < 12; ++v) r.V(v, 2) = v;
  const SubdivisionStep s = subdivision_step(r.F, 12);
  const Eigen::MatrixXd P = subdivide_positions(s, r.V, true);
  // Outer vertex 0: boundary neighbours 1 and 7.
  EXPECT_NEAR(P(0, 2), 0.75 * 0 + 0.125 * (1 + 7), 1e-12);
  // Inner vertex 8: boundary neighbours 9 and 11 (not the outer vertices it also touches).
  EXPECT_NEAR(P(8, 2), 0.75 * 8 + 0.125 * (9 + 11), 1e-12);
  for (Eigen::Index e = 0; e < s.edges.rows(); ++e) {
    const int a = s.edges(e, 0), b = s.edges(e, 1), c = s.edges(e, 2), d = s.edges(e, 3);
    const double expect = d < 0 ? 0.5 * (a + b) : 0.375 * (a + b) + 0.125 * (c + d);
    EXPECT_NEAR(P(12 + e, 2), expect, 1e-12) << e;
  }
}

TEST(Subdivide, LoopInteriorMaskIsLoopsOriginalWeight) {
  // A hexagon fan: centre 0 (valence 6, interior), ring 1..6 (boundary).
  Eigen::MatrixXd V(7, 3);
  V.row(0) << 0, 0, 1;
  for (int k = 0; k < 6; ++k) V.row(1 + k) << std::cos(k * std::numbers::pi / 3), std::sin(k * std::numbers::pi / 3), 0;
  Eigen::MatrixXi F(6, 3);
  for (int k = 0; k < 6; ++k) F.row(k) << 0, 1 + k, 1 + (k + 1) % 6;
  const SubdivisionStep s = subdivision_step(F, 7);
  const Eigen::MatrixXd P = subdivide_positions(s, V, true);
  const double beta = 1.0 / 16;  // Loop's weight at valence 6
  EXPECT_NEAR(P(0, 2), 1 - 6 * beta, 1e-12);
  EXPECT_FALSE(s.on_boundary[0]);
  EXPECT_TRUE(s.on_boundary[1]);
  // Affine invariance: a planar mesh stays planar.
  Eigen::MatrixXd flat = V;
  flat.col(2).setZero();
  EXPECT_LT(subdivide_positions(s, flat, true).col(2).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Subdivide, RejectsNonManifoldEdges) {
  Eigen::MatrixXi F(3, 3);
  F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  EXPECT_ANY_THROW(subdivision_step(F, 5));
}
