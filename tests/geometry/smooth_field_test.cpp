// The uniform Laplacian and the low-pass built on it, on literal meshes: exact values on two
// triangles; on a regular grid a linear field passes the filter unchanged (every interior
// vertex is its ring's mean), noise is cut, and mu = 0 is the identity.
#include <gtest/gtest.h>

#include <random>

#include "geometry/laplacian.h"
#include "geometry/smooth_field.h"
#include "test_support.h"

using namespace facerig;

TEST(UniformLaplacian, TwoTrianglesExact) {
  // 0-1-2 and 0-2-3: vertices 0 and 2 see three neighbours, 1 and 3 see two.
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 0, 2, 3;
  const Eigen::MatrixXd L = Eigen::MatrixXd(geometry::uniform_laplacian(F, 4));
  Eigen::MatrixXd want(4, 4);
  const double t = 1.0 / 3;
  want << 1, -t, -t, -t,  //
      -0.5, 1, -0.5, 0,   //
      -t, -t, 1, -t,      //
      -0.5, 0, -0.5, 1;
  EXPECT_LT((L - want).cwiseAbs().maxCoeff(), 1e-15);
  Eigen::MatrixXd D(4, 1);
  D << 1, 2, 3, 5;
  // Vertex 3: 5 - (1 + 3) / 2 = 3.
  EXPECT_NEAR(geometry::laplacian_norms(geometry::uniform_laplacian(F, 4), D)[3], 3.0, 1e-15);
}

TEST(SmoothField, KeepsALinearFieldCutsNoise) {
  const Mesh g = test::grid_mesh(30);
  const Eigen::Index n = g.V.rows();
  geometry::SmoothFieldData pre;
  geometry::smooth_field_precomputation(g.F, n, 30, pre);
  // A linear field of the grid coordinates (x, y of the vertex) and a constant.
  Eigen::MatrixXd lin(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) lin.row(i) << 0.3 * g.V(i, 0) - 0.1 * g.V(i, 1), 0.05 * g.V(i, 1), 2.5;
  EXPECT_LT((geometry::smooth_field(pre, lin) - lin).cwiseAbs().maxCoeff(), 1e-9);
  // Independent noise of 0.3 per component: its Laplacian falls fourfold (0.58 to 0.14), and what is
  // left stays within a tenth of the noise of the linear field it was added to.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.3);
  Eigen::MatrixXd noisy = lin;
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) noisy(i, k) += noise(rng);
  const Eigen::MatrixXd out = geometry::smooth_field(pre, noisy);
  const auto L = geometry::uniform_laplacian(g.F, n);
  const double before = geometry::laplacian_norms(L, noisy).mean(), after = geometry::laplacian_norms(L, out).mean();
  EXPECT_LT(after, before / 3.5) << before << " -> " << after;
  // Interior vertices (the border keeps more of its noise: fewer neighbours hold it).
  double err = 0;
  int count = 0;
  for (int y = 2; y < 28; ++y)
    for (int x = 2; x < 28; ++x, ++count) err += (out.row(y * 30 + x) - lin.row(y * 30 + x)).norm();
  EXPECT_LT(err / count, 0.2) << "interior mean error left of noise 0.52 (0.3 per axis)";
  // mu = 0: the identity.
  geometry::SmoothFieldData none;
  geometry::smooth_field_precomputation(g.F, n, 0, none);
  EXPECT_EQ(geometry::smooth_field(none, noisy), noisy);
  EXPECT_THROW(geometry::smooth_field_precomputation(g.F, n, -1, none), std::exception);
}
