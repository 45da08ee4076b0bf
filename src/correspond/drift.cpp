#include "correspond/drift.h"

#include <algorithm>

#include "core/error.h"
#include "geometry/mesh_query.h"

namespace facerig::correspond {

DriftStats correspondence_drift(const Eigen::MatrixXd& RN, const Eigen::MatrixXd& RE, const Mesh& GN,
                                const Mesh& GE, double max_gt_distance) {
  if (RN.rows() != RE.rows()) throw Error("drift: results differ in vertex count");
  if (GN.V.rows() != GE.V.rows() || GN.F.rows() != GE.F.rows())
    throw Error("drift: ground-truth meshes differ in topology");
  const geometry::MeshQuery q(GN.V, GN.F);
  std::vector<double> d;
  d.reserve(std::size_t(RN.rows()));
  for (Eigen::Index i = 0; i < RN.rows(); ++i) {
    const auto c = q.closest_point(RN.row(i).transpose(), max_gt_distance);
    if (!c) continue;  // over a hole, or beyond the ground truth's region
    Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
    for (int k = 0; k < 3; ++k) p += c->bary[k] * GE.V.row(GE.F(c->face, k));
    d.push_back((RE.row(i) - p).norm());
  }
  DriftStats s;
  s.vertices = int(d.size());
  static_cast<Summary&>(s) = summarize(std::move(d));
  return s;
}

}  // namespace facerig::correspond
