#include "geometry/normals.h"

#include <Eigen/Geometry>

namespace facerig::geometry {

Eigen::MatrixXd face_normals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) {
  Eigen::MatrixXd N(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    N.row(f) = len > 0 ? Eigen::RowVector3d((n / len).transpose()) : Eigen::RowVector3d::Zero();
  }
  return N;
}

Eigen::MatrixXd interpolated_normals(const std::vector<SurfacePoint>& at, const Eigen::MatrixXi& F, const Eigen::MatrixXd& N) {
  Eigen::MatrixXd out(Eigen::Index(at.size()), 3);
  for (std::size_t i = 0; i < at.size(); ++i) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a) n += at[i].bary[a] * N.row(F(at[i].face, a)).transpose();
    const double len = n.norm();
    out.row(Eigen::Index(i)) = (len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero()).transpose();
  }
  return out;
}

}  // namespace facerig::geometry
