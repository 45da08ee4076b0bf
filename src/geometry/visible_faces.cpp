#include "geometry/visible_faces.h"

#include <cmath>
#include <numbers>

#include "geometry/mesh_query.h"
#include "geometry/normals.h"

namespace facerig::geometry {

std::vector<bool> visible_faces(const MeshQuery& surface, const std::vector<Eigen::Vector3d>& views, double min_cos) {
  const Eigen::MatrixXd& V = surface.V();
  const Eigen::MatrixXi& F = surface.F();
  std::vector<bool> seen(std::size_t(F.rows()), false);
  if (V.rows() == 0) return seen;
  const double lift = 1e-4 * (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  const Eigen::MatrixXd N = face_normals(V, F);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d n = N.row(f).transpose();
    if (n.squaredNorm() == 0) continue;  // degenerate
    const Eigen::Vector3d centre = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3 + lift * n;
    for (const Eigen::Vector3d& view : views) {
      if (n.dot(view) < min_cos) continue;
      if (!surface.first_hit(centre, view)) {
        seen[std::size_t(f)] = true;
        break;
      }
    }
  }
  return seen;
}

std::vector<Eigen::Vector3d> scanner_views(const Eigen::Matrix3d& axes, const std::vector<double>& yaw_deg,
                                           const std::vector<double>& pitch_deg) {
  std::vector<Eigen::Vector3d> views;
  const Eigen::Vector3d x = axes.row(0), y = axes.row(1), z = axes.row(2);
  for (double yaw : yaw_deg)
    for (double pitch : pitch_deg) {
      const double u = yaw * std::numbers::pi / 180, v = pitch * std::numbers::pi / 180;
      // Out of the face, turned towards +x by the yaw and towards +y by the pitch.
      views.push_back(std::cos(v) * (std::cos(u) * z + std::sin(u) * x) + std::sin(v) * y);  // unit: x, y, z orthonormal
    }
  return views;
}

}  // namespace facerig::geometry
