#include "correspond/lip_seam.h"

#include <Eigen/Geometry>
#include <cmath>
#include <optional>

#include "geometry/mesh_query.h"

namespace facerig::correspond {

LipSeamReport put_lips_in_seam(landmarks::Landmarks& lm, const geometry::MeshQuery& query, const LipSeamOptions& o) {
  LipSeamReport rep;
  const double h = landmarks::face_size(lm);
  const Eigen::Matrix3d A = landmarks::face_axes(lm);
  const Eigen::Vector3d up = A.row(1).transpose(), out = A.row(2).transpose();
  // The scan's point seen along the face's viewing direction at height s above m: the ray
  // comes from in front of the face (a face is never 0.5 h deep at the lips).
  auto seen_at = [&](const Eigen::Vector3d& m, double s) -> std::optional<Eigen::Vector3d> {
    const Eigen::Vector3d from = m + s * up + 0.5 * h * out;
    if (const auto hit = query.first_hit(from, -out, 0, h)) return hit->point;
    return std::nullopt;
  };
  const int upper_lower[3][2] = {{landmarks::index_of("lip_upper_inner_r"), landmarks::index_of("lip_lower_inner_r")},
                                 {landmarks::index_of("lip_upper_inner_c"), landmarks::index_of("lip_lower_inner_c")},
                                 {landmarks::index_of("lip_upper_inner_l"), landmarks::index_of("lip_lower_inner_l")}};
  const int outer_up = landmarks::index_of("lip_upper_outer_r"), outer_low = landmarks::index_of("lip_lower_outer_r");
  // The profile stays on the lips: at most half the red of the lips above and below.
  const double lips = std::abs((lm[outer_up] - lm[outer_low]).dot(up.transpose()));
  const double reach = std::min(o.reach * h, 0.5 * lips);
  for (const auto& pair : upper_lower) {
    const int u = pair[0], l = pair[1];
    const Eigen::Vector3d pu = lm[u].transpose(), pl = lm[l].transpose();
    if ((pu - pl).norm() >= o.closed_gap * h || reach <= 0) continue;  // open here: the points are the lips' edges
    const Eigen::Vector3d m = 0.5 * (pu + pl);
    // Phase 1, the profile: depth along the face's axis, and the gaps where nothing returned.
    const int n = int(std::ceil(reach / (o.step * h)));
    std::vector<std::optional<Eigen::Vector3d>> p(std::size_t(2 * n + 1));
    for (int k = -n; k <= n; ++k) p[std::size_t(k + n)] = seen_at(m, k * o.step * h);
    // Phase 2, the crease: a slit between seen points, else the deepest seen point that is a
    // valley (deeper than the profile at both ends of the window).
    std::optional<double> crease;
    int first_seen = -1, last_seen = -1;
    for (int k = 0; k <= 2 * n; ++k)
      if (p[std::size_t(k)]) last_seen = k, first_seen = first_seen < 0 ? k : first_seen;
    if (first_seen < 0) continue;
    for (int k = first_seen; k <= last_seen && !crease; ++k)
      if (!p[std::size_t(k)]) {
        int e = k;
        while (!p[std::size_t(e)]) ++e;
        crease = 0.5 * (k - 1 + e) - n;  // the slit's middle, in steps
      }
    if (!crease) {
      if (first_seen != 0 || last_seen != 2 * n) continue;  // the profile leaves the scan: not sure
      int deepest = 0;
      for (int k = 1; k <= 2 * n; ++k)
        if (p[std::size_t(k)]->dot(out) < p[std::size_t(deepest)]->dot(out)) deepest = k;
      if (deepest == 0 || deepest == 2 * n) continue;  // no valley inside the window
      crease = deepest - n;
    }
    // Phase 3, both points into the seam, parted a little so the mouth opening keeps its shape.
    const double s = *crease * o.step * h;
    for (const auto& [id, side] : {std::pair{u, 1.0}, std::pair{l, -1.0}}) {
      // On a slit, the seen point nearest the crease on this side.
      std::optional<Eigen::Vector3d> q;
      for (double t = o.parting * h; !q && t <= reach; t += o.step * h) q = seen_at(m, s + side * t);
      if (!q) continue;
      const double by = (*q - lm[id].transpose()).norm();
      lm.P.row(id) = q->transpose();
      rep.moved.push_back(id);
      rep.moved_by.push_back(by);
    }
  }
  return rep;
}

}  // namespace facerig::correspond
