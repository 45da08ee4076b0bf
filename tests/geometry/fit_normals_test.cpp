// The two resampling blocks on literal meshes: fit_normals leaves a plane that already has its
// target normals exactly where it is and bends a flat grid towards a tilted normal field;
// relax_on_surface evens out a crowded grid without leaving its plane or moving pinned points.
#include <gtest/gtest.h>

#include "core/mesh.h"
#include "geometry/fit_normals.h"
#include "geometry/mesh_query.h"
#include "geometry/relax_on_surface.h"
#include "test_support.h"

using namespace facerig;

namespace {

// An n by n grid of unit squares in the plane z = 0, two triangles each, counter-clockwise.
Mesh flat_grid(int n) {
  Mesh m;
  m.V.resize(n * n, 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) m.V.row(y * n + x) << x, y, 0;
  m.F = test::grid_triangles(n);
  return m;
}

}  // namespace

TEST(FitNormals, APlaneWithItsOwnNormalsStaysAndATiltIsFollowed) {
  const Mesh g = flat_grid(12);
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(g.V.rows(), 3);
  T.col(2).setOnes();
  EXPECT_LT((geometry::fit_normals(g.V, g.F, T) - g.V).cwiseAbs().maxCoeff(), 1e-12);
  // Target normals tilted about y by 0.1 rad everywhere: the surface that has them is the
  // plane z = -tan(0.1) x (up to a constant), which the fit approaches.
  const double a = 0.1;
  T.col(0).setConstant(std::sin(a));
  T.col(2).setConstant(std::cos(a));
  const Eigen::MatrixXd P = geometry::fit_normals(g.V, g.F, T, 1e-4);
  const Eigen::MatrixXd N = vertex_normals(P, g.F);
  double worst = 0;
  for (Eigen::Index i = 0; i < N.rows(); ++i) worst = std::max(worst, std::acos(std::min(1.0, N.row(i).dot(T.row(i)))));
  EXPECT_LT(worst, 0.01);  // rad, from 0.1
}

TEST(RelaxOnSurface, EvensACrowdedGridAndStaysOnItsPlane) {
  const int n = 11;
  const Mesh g = flat_grid(n);
  const double extent = g.V.col(0).maxCoeff();
  // Crowd the columns towards x = 0: x -> x^2 / extent.
  Eigen::MatrixXd V = g.V;
  V.col(0) = V.col(0).array().square() / extent;
  const geometry::MeshQuery plane(g.V, g.F);
  std::vector<bool> pinned(std::size_t(V.rows()), false);
  pinned[0] = true;
  for (int i = 0; i < n; ++i)  // the border: relaxation would shrink it
    pinned[std::size_t(i)] = pinned[std::size_t((n - 1) * n + i)] = pinned[std::size_t(i * n)] = pinned[std::size_t(i * n + n - 1)] = true;
  const auto at = geometry::relax_on_surface(V, g.F, plane, pinned, 20);
  ASSERT_EQ(at.size(), std::size_t(V.rows()));
  auto spread = [&](const Eigen::MatrixXd& P) {  // shortest over longest edge along x in row 5
    double lo = 1e9, hi = 0;
    for (int c = 0; c < 10; ++c) {
      const double d = P(5 * n + c + 1, 0) - P(5 * n + c, 0);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    return lo / hi;
  };
  Eigen::MatrixXd R(V.rows(), 3);
  for (std::size_t i = 0; i < at.size(); ++i) R.row(Eigen::Index(i)) = at[i].point.transpose();
  EXPECT_LT(spread(V), 0.15);
  EXPECT_GT(spread(R), 2 * spread(V));
  EXPECT_LT(R.col(2).cwiseAbs().maxCoeff(), 1e-9);  // on the plane
  EXPECT_LT((R.row(0) - V.row(0)).norm(), 1e-12);   // pinned
}
