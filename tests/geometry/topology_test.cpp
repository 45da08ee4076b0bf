// Borders on literal meshes: a square's four sides, none on a closed tetrahedron, a side that
// three triangles share is no border, and a vertex index no triangle uses is no problem.
#include <gtest/gtest.h>

#include "geometry/topology.h"

using namespace facerig::geometry;

namespace {
Eigen::MatrixXi faces(std::initializer_list<std::array<int, 3>> rows) {
  Eigen::MatrixXi F(Eigen::Index(rows.size()), 3);
  Eigen::Index r = 0;
  for (const auto& t : rows) F.row(r++) << t[0], t[1], t[2];
  return F;
}
}  // namespace

TEST(Topology, SquareHasFourBorderSidesAndItsDiagonalIsInside) {
  // 3---2
  // | / |   triangles (0 1 2) and (0 2 3): the diagonal 0-2 is shared
  // 0---1
  const Eigen::MatrixXi F = faces({{0, 1, 2}, {0, 2, 3}});
  const Borders b = find_borders(F, 4);
  EXPECT_EQ(b.edge[0], 0b101);  // the sides opposite corners 0 (1-2) and 2 (0-1), not 2-0
  EXPECT_EQ(b.edge[1], 0b011);  // opposite corners 0 (2-3) and 1 (3-0), not 0-2
  EXPECT_EQ(std::vector<bool>({true, true, true, true}), b.vertex);
  const auto e = border_edges(F);
  const std::vector<std::array<int, 2>> expected = {{1, 2}, {0, 1}, {2, 3}, {3, 0}};  // as the triangles wind them
  EXPECT_EQ(expected, e);
  EXPECT_EQ(border_edges(F, b), e);
  EXPECT_EQ(std::vector<bool>({true, true}), faces_touching_border(F, 4));
}

TEST(Topology, ClosedTetrahedronHasNoBorder) {
  const Eigen::MatrixXi F = faces({{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}});
  const Borders b = find_borders(F, 4);
  for (auto bits : b.edge) EXPECT_EQ(bits, 0);
  for (bool v : b.vertex) EXPECT_FALSE(v);
  EXPECT_TRUE(border_edges(F).empty());
}

TEST(Topology, SideOfThreeTrianglesIsNoBorderAndUnusedVerticesAreNot) {
  // A fin: three triangles on the side 0-1, apexes 2, 3, 4; vertex 5 in no triangle.
  const Eigen::MatrixXi F = faces({{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
  const Borders b = find_borders(F, 6);
  EXPECT_EQ(border_edges(F, b).size(), 6u);  // each apex's two sides
  for (auto bits : b.edge) EXPECT_EQ(bits & 0b100, 0);  // side 0-1 is opposite corner 2 in each
  EXPECT_FALSE(b.vertex[5]);
}
