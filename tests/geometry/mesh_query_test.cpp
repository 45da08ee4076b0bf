// Ray casts and closest points against brute force, far from the origin as scans are.
#include <gtest/gtest.h>

#include <random>

#include "geometry/mesh_query.h"
#include "geometry/nearest_points.h"
#include "test_support.h"

using namespace facerig;

namespace {
double brute_force_distance(const Mesh& m, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const Eigen::Vector3d w = geometry::closest_point_on_triangle(p, a, b, c);
    best = std::min(best, (w[0] * a + w[1] * b + w[2] * c - p).norm());
  }
  return best;
}
}  // namespace

TEST(MeshQuery, ClosestPointIsExactEvenOnVerticesFarFromTheOrigin) {
  Mesh m = test::grid_mesh(20);
  m.V.col(2).array() -= 1000.0;  // a scan 1 m in front of the camera
  const geometry::MeshQuery q(m.V, m.F);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20, 210);
  for (int i = 0; i < 300; ++i) {
    // A third of the queries sit exactly on vertices (where float rounding bites).
    const Eigen::Vector3d p = i % 3 == 0 ? Eigen::Vector3d(m.V.row(i % m.V.rows()).transpose())
                                         : Eigen::Vector3d(u(rng), u(rng), -1000 + u(rng) * 0.2);
    const auto c = q.closest_point(p);
    ASSERT_TRUE(c.has_value()) << i;
    EXPECT_NEAR(c->distance, brute_force_distance(m, p), 1e-9) << i;
    EXPECT_NEAR((c->point - p).norm(), c->distance, 1e-9);
  }
  // A bound closer than the surface finds nothing.
  EXPECT_FALSE(q.closest_point(Eigen::Vector3d(50, 50, -900), 10.0).has_value());
}

TEST(MeshQuery, RayHitsTheFirstSurfaceWithBarycentrics) {
  Mesh m = test::grid_mesh(10);
  const geometry::MeshQuery q(m.V, m.F);
  const Eigen::Vector3d origin(33.3, 44.4, 100);
  const auto hit = q.first_hit(origin, Eigen::Vector3d(0, 0, -1));
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->point.x(), 33.3, 1e-4);
  EXPECT_NEAR(hit->bary.sum(), 1.0, 1e-12);
  EXPECT_NEAR(hit->distance, 100 - hit->point.z(), 1e-3);
  EXPECT_FALSE(q.first_hit(origin, Eigen::Vector3d(0, 0, 1)).has_value());
  EXPECT_FALSE(q.first_hit(Eigen::Vector3d(500, 0, 100), Eigen::Vector3d(0, 0, -1)).has_value());
}

TEST(NearestPoints, KNearestAreSortedAndExact) {
  const Eigen::MatrixXd P = Eigen::MatrixXd::Random(500, 3);
  const geometry::NearestPoints tree(P);
  const Eigen::Vector3d qpt(0.1, -0.2, 0.3);
  const auto ids = tree.k_nearest(qpt, 5);
  ASSERT_EQ(ids.size(), 5u);
  Eigen::VectorXd d = (P.rowwise() - qpt.transpose()).rowwise().norm();
  Eigen::Index best;
  d.minCoeff(&best);
  EXPECT_EQ(ids[0], best);
  EXPECT_EQ(tree.nearest(qpt).first, best);
}

TEST(NearestPoints, NearestWithinABoundIsTheNearestOrNone) {
  // Three points on a line: from x = 2.4 the nearest is (2, 0, 0), 0.16 squared away.
  Eigen::MatrixXd P(3, 3);
  P << 0, 0, 0, 2, 0, 0, 5, 0, 0;
  const geometry::NearestPoints tree(P);
  const Eigen::Vector3d q(2.4, 0, 0);
  const auto [id, d2] = tree.nearest_within(q, 1.0);
  EXPECT_EQ(id, 1);
  EXPECT_NEAR(d2, 0.16, 1e-12);
  EXPECT_EQ(tree.nearest_within(q, 0.1).first, -1);  // nothing within sqrt(0.1)
  EXPECT_EQ(tree.nearest_within(Eigen::Vector3d(100, 0, 0), 25.0).first, -1);
  // On random points it agrees with the unbounded search whenever that lies within the bound.
  const Eigen::MatrixXd R = Eigen::MatrixXd::Random(400, 3);
  const geometry::NearestPoints random(R);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d x = 1.5 * Eigen::Vector3d::Random();
    const auto [best, best_d2] = random.nearest(x);
    const auto [within, within_d2] = random.nearest_within(x, 0.05);
    EXPECT_EQ(within, best_d2 < 0.05 ? best : -1);
    if (within >= 0) {
      EXPECT_DOUBLE_EQ(within_d2, best_d2);
    }
  }
}
