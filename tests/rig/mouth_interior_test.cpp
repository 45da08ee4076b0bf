// The mouth pocket: on the template's inner border, behind the lips, and moving with them.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>

#include "core/error.h"
#include "landmarks/facerig48.h"
#include "rig/mouth_interior.h"
#include "test_support.h"

using namespace facerig;

namespace {
Eigen::RowVector3d triangle_normal(const Eigen::MatrixXd& P, const Eigen::RowVector3i& f) {
  const Eigen::RowVector3d a = P.row(f(0)), b = P.row(f(1)), c = P.row(f(2));
  return (b - a).cross(c - a);
}
}  // namespace

TEST(MouthInterior, LiesOnTheLipLineRecedesIntoTheHeadAndFollowsEveryPose) {
  const rig::Rig& r = test::sample_rig(1);
  const rig::MouthInterior m = rig::mouth_interior(r.neutral);
  // The loop is the inner lip line: all eight mouth landmarks (14..21) on it, in order.
  ASSERT_GE(m.loop.size(), 8u);
  EXPECT_EQ(m.loop[0], 14);
  std::vector<std::size_t> at;
  for (int k = 14; k <= 21; ++k) {
    const auto it = std::find(m.loop.begin(), m.loop.end(), k);
    ASSERT_NE(it, m.loop.end()) << k;
    at.push_back(std::size_t(it - m.loop.begin()));
  }
  EXPECT_TRUE(std::is_sorted(at.begin(), at.end()) || std::is_sorted(at.rbegin(), at.rend()));
  EXPECT_EQ(m.B.rows(), m.D.rows());
  EXPECT_LT((m.B.rowwise().sum().array() - 1).abs().maxCoeff(), 1e-12);

  const Eigen::MatrixXd C = rig::place_mouth_interior(m, r.neutral.V);
  // Ring 0 is the lip line itself; the back is behind it by half the mouth's width.
  for (std::size_t i = 0; i < m.loop.size(); ++i) EXPECT_LT((C.row(Eigen::Index(i)) - r.neutral.V.row(m.loop[i])).norm(), 1e-12);
  const auto lm = landmarks::template_landmarks(r.neutral.V);
  const double width = (lm[18] - lm[14]).norm();
  // (Out of the face: z of the frame of landmarks-48.md, from the eye corners, bridge and chin.)
  const Eigen::RowVector3d front = landmarks::face_axes(lm[28].transpose(), lm[34].transpose(), lm[36].transpose(), lm[4].transpose()).col(2).transpose();
  const Eigen::RowVector3d lips = C.topRows(Eigen::Index(m.loop.size())).colwise().mean();
  const double back = (C.row(C.rows() - 1) - lips).dot(front);
  EXPECT_NEAR(back, -0.5 * width, 1e-9) << "the pocket's back lies half the mouth's width behind the lips";
  // Its triangles face out of the mouth.
  Eigen::RowVector3d n = Eigen::RowVector3d::Zero();
  for (Eigen::Index t = 0; t < m.F.rows(); ++t) n += triangle_normal(C, m.F.row(t));
  EXPECT_GT(n.dot(front), 0);
  // Posed: the pocket's lip ring moves exactly with the lips (jaw opening in "surprise").
  const MorphTarget* s = r.find("surprise");
  ASSERT_NE(s, nullptr);
  const Eigen::MatrixXd posed = r.neutral.V + s->D;
  const Eigen::MatrixXd Cp = rig::place_mouth_interior(m, posed);
  for (std::size_t i = 0; i < m.loop.size(); ++i) EXPECT_LT((Cp.row(Eigen::Index(i)) - posed.row(m.loop[i])).norm(), 1e-12);
  EXPECT_THROW(rig::mouth_interior(test::grid_mesh()), Error);
}
