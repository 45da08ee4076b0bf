#include "align/icp.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <vector>

#include "core/error.h"
#include "geometry/nearest_points.h"

namespace facerig::align {

IcpResult icp_point_to_plane(const Eigen::MatrixXd& source, const Eigen::MatrixXd& target,
                             const Eigen::MatrixXd& normals, const RigidTransform& initial,
                             const IcpOptions& o) {
  if (source.rows() < 6 || target.rows() < 6) throw Error("icp: needs at least 6 points on each side");
  if (normals.rows() != target.rows()) throw Error("icp: one normal per target point is needed");
  const geometry::NearestPoints tree(target);
  IcpResult res;
  res.T = initial;
  struct Pair {
    Eigen::Vector3d p, q, n;
    double r;
  };
  std::vector<Pair> pairs;
  pairs.reserve(std::size_t(source.rows()));
  for (res.iterations = 1; res.iterations <= o.max_iterations; ++res.iterations) {
    pairs.clear();
    for (Eigen::Index i = 0; i < source.rows(); ++i) {
      const Eigen::Vector3d p = res.T.apply(Eigen::Vector3d(source.row(i).transpose()));
      const auto [id, d2] = tree.nearest(p);
      if (id < 0 || d2 > o.max_pair_distance * o.max_pair_distance) continue;
      const Eigen::Vector3d q = target.row(id).transpose(), n = normals.row(id).transpose();
      if (!(n.squaredNorm() > 0.5)) continue;  // no normal (an unused vertex)
      pairs.push_back({p, q, n, std::abs((p - q).dot(n))});
    }
    if (pairs.size() < 6) throw Error("icp: fewer than 6 pairs within " + std::to_string(o.max_pair_distance) +
                                      ": are the meshes roughly aligned and in the same units?");
    // Trim the worst pairs (the parts one scan has and the other lacks).
    const std::size_t keep = std::max<std::size_t>(6, std::size_t(double(pairs.size()) * (1 - o.trim_fraction)));
    std::nth_element(pairs.begin(), pairs.begin() + long(keep - 1), pairs.end(),
                     [](const Pair& a, const Pair& b) { return a.r < b.r; });
    pairs.resize(keep);
    // Minimise sum ((p + w x p + t - q) . n)^2 over x = (w, t).
    Eigen::Matrix<double, 6, 6> AtA = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> Atb = Eigen::Matrix<double, 6, 1>::Zero();
    double sq = 0;
    for (const Pair& pr : pairs) {
      Eigen::Matrix<double, 6, 1> a;
      a << pr.p.cross(pr.n), pr.n;
      const double b = (pr.q - pr.p).dot(pr.n);
      AtA += a * a.transpose();
      Atb += a * b;
      sq += b * b;
    }
    res.rms = std::sqrt(sq / double(pairs.size()));
    res.pairs = int(pairs.size());
    const Eigen::Matrix<double, 6, 1> x = AtA.ldlt().solve(Atb);
    if (!x.allFinite()) break;
    RigidTransform step;
    const Eigen::Vector3d w = x.head<3>();
    if (w.norm() > 0) step.R = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    step.t = x.tail<3>();
    res.T = step.after(res.T);
    if (w.norm() + step.t.norm() < o.tolerance) break;
  }
  res.iterations = std::min(res.iterations, o.max_iterations);
  return res;
}

}  // namespace facerig::align
