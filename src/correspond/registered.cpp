#include "correspond/registered.h"

#include "core/error.h"

namespace facerig::correspond {

std::vector<geometry::SurfacePoint> locate_on(const geometry::MeshQuery& surface, const Eigen::MatrixXd& P) {
  std::vector<geometry::SurfacePoint> at(std::size_t(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const auto sp = surface.closest_point(P.row(i).transpose());
    if (!sp) throw Error("registered: point " + std::to_string(i) + " finds no closest point on the mesh");
    at[std::size_t(i)] = *sp;
  }
  return at;
}

Eigen::MatrixXd carry_points(const std::vector<geometry::SurfacePoint>& at, const Eigen::MatrixXi& F,
                             const Eigen::MatrixXd& V) {
  Eigen::MatrixXd out(Eigen::Index(at.size()), 3);
  for (std::size_t i = 0; i < at.size(); ++i) {
    Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
    for (int j = 0; j < 3; ++j) p += at[i].bary[j] * V.row(F(at[i].face, j));
    out.row(Eigen::Index(i)) = p;
  }
  return out;
}

}  // namespace facerig::correspond
