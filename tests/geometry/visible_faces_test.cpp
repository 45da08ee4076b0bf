// What a scanner in front of a surface sees, on literal meshes: a square behind another is
// hidden, one facing away is not seen, and the walls of a pit are seen only from the side.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "geometry/mesh_query.h"
#include "geometry/visible_faces.h"

using namespace facerig::geometry;

namespace {

// Appends the square of side s centred at c with unit normal n (two triangles, wound so that
// their normal is n), with u one of its edge directions.
void add_square(Eigen::MatrixXd& V, Eigen::MatrixXi& F, const Eigen::Vector3d& c, const Eigen::Vector3d& n,
                const Eigen::Vector3d& u, double s) {
  const Eigen::Vector3d v = n.cross(u);
  const Eigen::Index b = V.rows();
  V.conservativeResize(b + 4, 3);
  V.row(b) = c - s / 2 * u - s / 2 * v;
  V.row(b + 1) = c + s / 2 * u - s / 2 * v;
  V.row(b + 2) = c + s / 2 * u + s / 2 * v;
  V.row(b + 3) = c - s / 2 * u + s / 2 * v;
  const Eigen::Index f = F.rows();
  F.conservativeResize(f + 2, 3);
  F.row(f) << int(b), int(b + 1), int(b + 2);
  F.row(f + 1) << int(b), int(b + 2), int(b + 3);
}

}  // namespace

TEST(VisibleFaces, ASquareBehindAnotherIsHiddenAndOneFacingAwayIsNotSeen) {
  Eigen::MatrixXd V(0, 3);
  Eigen::MatrixXi F(0, 3);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), x = Eigen::Vector3d::UnitX();
  add_square(V, F, {0, 0, 0}, z, x, 2);     // faces 0, 1: in front
  add_square(V, F, {0, 0, -1}, z, x, 1);    // faces 2, 3: right behind it
  add_square(V, F, {5, 0, 0}, -z, x, 1);    // faces 4, 5: beside it, facing away
  add_square(V, F, {-5, 0, -1}, z, x, 1);   // faces 6, 7: beside it, behind nothing
  const MeshQuery q(V, F);
  const std::vector<bool> seen = visible_faces(q, {z});
  EXPECT_EQ(seen, (std::vector<bool>{true, true, false, false, false, false, true, true}));
  // From 80 degrees to its side (away from the others) the square behind nothing is in view (its normal's cosine 0.17 > 0.1)...
  const Eigen::Vector3d side = (std::cos(80 * M_PI / 180) * z - std::sin(80 * M_PI / 180) * x).normalized();
  EXPECT_TRUE(visible_faces(q, {side})[6]);
  // ...but not at a grazing 88 degrees (cosine 0.03).
  const Eigen::Vector3d grazing = (std::cos(88 * M_PI / 180) * z - std::sin(88 * M_PI / 180) * x).normalized();
  EXPECT_FALSE(visible_faces(q, {grazing})[6]);
}

TEST(VisibleFaces, APitsWallsAreSeenFromTheSideOnlyAndItsBottomFromTheFront) {
  // A pit 4 wide and 1 deep, open towards +z: the bottom at z = -1, two walls facing inwards.
  Eigen::MatrixXd V(0, 3);
  Eigen::MatrixXi F(0, 3);
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  add_square(V, F, {0, 0, -1}, z, x, 4);       // 0, 1: bottom
  add_square(V, F, {-2, 0, -0.5}, x, y, 1);    // 2, 3: the wall at x = -2, facing +x
  add_square(V, F, {2, 0, -0.5}, -x, y, 1);    // 4, 5: the wall at x = +2, facing -x
  const MeshQuery q(V, F);
  EXPECT_EQ(visible_faces(q, {z}), (std::vector<bool>{true, true, false, false, false, false}));
  // Turned 60 degrees towards +x: the wall facing +x is seen over the other, which faces away.
  const std::vector<Eigen::Vector3d> views = scanner_views(Eigen::Matrix3d::Identity(), {60}, {0});
  ASSERT_EQ(views.size(), 1u);
  EXPECT_NEAR(views[0].dot(x), std::sin(60 * M_PI / 180), 1e-12);
  const std::vector<bool> seen = visible_faces(q, views);
  EXPECT_TRUE(seen[2] && seen[3]);
  EXPECT_FALSE(seen[4] || seen[5]);
  // Pitched 30 degrees up, the view turns towards +y.
  EXPECT_NEAR(scanner_views(Eigen::Matrix3d::Identity(), {0}, {30})[0].dot(y), 0.5, 1e-12);
}
