#include "geometry/relax_on_surface.h"

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/mesh.h"
#include "geometry/laplacian.h"

namespace facerig::geometry {

std::vector<SurfacePoint> relax_on_surface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const MeshQuery& surface,
                                           const std::vector<bool>& pinned, int iterations, double step) {
  const Eigen::Index n = V.rows();
  if (Eigen::Index(pinned.size()) != n) throw Error("relax_on_surface: one pinned flag per vertex is needed");
  const auto rings = unique_rings(F, n);
  std::vector<SurfacePoint> at(static_cast<std::size_t>(n));
  auto locate = [&](const Eigen::MatrixXd& P, Eigen::Index i, double reach) {
    const auto hit = surface.closest_point(P.row(i).transpose(), reach);
    if (hit) return *hit;
    // Nothing within reach (cannot happen for points on the surface): stay where it was.
    return at[std::size_t(i)];
  };
  Eigen::MatrixXd P = V;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto hit = surface.closest_point(V.row(i).transpose());
    if (!hit) throw Error("relax_on_surface: a vertex finds no surface");
    at[std::size_t(i)] = *hit;
  }
  for (int it = 0; it < iterations; ++it) {
    const Eigen::MatrixXd N = vertex_normals(P, F);
    Eigen::MatrixXd next = P;
    tbb::parallel_for(Eigen::Index(0), n, [&](Eigen::Index i) {
      const auto& ring = rings[std::size_t(i)];
      if (pinned[std::size_t(i)] || ring.empty()) return;
      Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
      double reach = 0;
      for (int j : ring) {
        c += P.row(j);
        reach = std::max(reach, (P.row(j) - P.row(i)).norm());
      }
      c /= double(ring.size());
      Eigen::RowVector3d d = step * (c - P.row(i));
      d -= d.dot(N.row(i)) * N.row(i);  // along the tangent plane only
      next.row(i) = P.row(i) + d;
      at[std::size_t(i)] = locate(next, i, 2 * reach + 1e-9);
      next.row(i) = at[std::size_t(i)].point.transpose();
    });
    P = std::move(next);
  }
  return at;
}

}  // namespace facerig::geometry
