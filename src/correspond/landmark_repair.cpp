#include "correspond/landmark_repair.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <limits>
#include <unordered_map>

#include "correspond/track.h"
#include "geometry/mesh_query.h"

namespace facerig::correspond {

LandmarkRepair repair_edge_landmarks(const landmarks::Landmarks& neutral, landmarks::Landmarks& expr,
                                     const geometry::MeshQuery& query, double edge_fraction) {
  LandmarkRepair out;
  const Eigen::VectorXd to_border = landmark_border_distance(expr, query);  // infinite without a border
  const double tolerance = edge_fraction * landmarks::face_size(expr);
  std::vector<bool> unreliable(landmarks::kCount, false);
  for (int k = 0; k < landmarks::kContourCount; ++k)
    if (to_border[k] <= tolerance) unreliable[std::size_t(k)] = true;
  if (std::none_of(unreliable.begin(), unreliable.end(), [](bool b) { return b; })) return out;

  // Rigid motion neutral -> expression from points expressions move least.
  using landmarks::index_of;
  std::vector<int> stable;
  for (const char* n : {"eye_outer_r", "eye_inner_r", "eye_inner_l", "eye_outer_l", "nose_bridge", "nose_tip",
                        "subnasale", "nostril_r", "nostril_l", "temple_r", "temple_l", "forehead_r", "forehead_c",
                        "forehead_l"})
    if (!unreliable[std::size_t(index_of(n))]) stable.push_back(index_of(n));
  if (stable.size() < 4) return out;
  Eigen::Matrix3Xd from(3, Eigen::Index(stable.size())), to(3, Eigen::Index(stable.size()));
  for (std::size_t i = 0; i < stable.size(); ++i) {
    from.col(Eigen::Index(i)) = neutral[stable[i]].transpose();
    to.col(Eigen::Index(i)) = expr[stable[i]].transpose();
  }
  const Eigen::Matrix4d T = Eigen::umeyama(from, to, false);
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  out.rigid_rms = std::sqrt(((R * from).colwise() + t - to).squaredNorm() / double(stable.size()));

  // Non-rigid part: displacement of every reliable landmark after the rigid motion,
  // spread by a Gaussian of a fifth of the face size.
  const double h = landmarks::face_size(neutral);
  const double sigma = 0.2 * h;
  for (int k = 0; k < landmarks::kContourCount; ++k) {
    if (!unreliable[std::size_t(k)]) continue;
    const Eigen::Vector3d nk = neutral[k].transpose();
    Eigen::Vector3d disp = Eigen::Vector3d::Zero();
    double wsum = 0;
    for (int j = 0; j < landmarks::kCount; ++j) {
      if (unreliable[std::size_t(j)]) continue;
      const Eigen::Vector3d nj = neutral[j].transpose();
      const double w = std::exp(-(nk - nj).squaredNorm() / (2 * sigma * sigma));
      disp += w * (expr[j].transpose() - (R * nj + t));
      wsum += w;
    }
    Eigen::Vector3d p = R * nk + t + (wsum > 1e-12 ? Eigen::Vector3d(disp / wsum) : Eigen::Vector3d::Zero());
    if (const auto c = query.closest_point(p)) p = c->point;
    out.replaced.push_back(k);
    out.moved_by.push_back((p - expr[k].transpose()).norm());
    expr.P.row(k) = p.transpose();
  }
  return out;
}

}  // namespace facerig::correspond
