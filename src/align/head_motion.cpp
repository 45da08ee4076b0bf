#include "align/head_motion.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "align/stable_region.h"
#include "core/error.h"
#include "geometry/mesh_query.h"
#include "geometry/nearest_points.h"
#include "geometry/topology.h"
#include "landmarks/facerig48.h"

namespace facerig::align {

HeadReference face_reference(const Eigen::MatrixXd& face) {
  HeadReference ref;
  ref.face = face;
  ref.prior = stable_region_weights(face);
  ref.h = landmarks::face_size(landmarks::template_landmarks(face));
  return ref;
}

HeadReference head_reference(const Eigen::MatrixXd& face, const Mesh& neutral_scan, const HeadMotionOptions& o) {
  HeadReference ref = face_reference(face);
  // Up the face: from the mouth corners' middle to the outer eye corners'.
  auto row = [&](const char* name) { return Eigen::Vector3d(face.row(landmarks::index_of(name)).transpose()); };
  const Eigen::Vector3d mouth = (row("mouth_corner_l") + row("mouth_corner_r")) / 2;
  const Eigen::Vector3d up = ((row("eye_outer_l") + row("eye_outer_r")) / 2 - mouth).normalized();
  const geometry::NearestPoints near_face(face);
  const std::vector<bool> border = geometry::find_borders(neutral_scan.F, neutral_scan.V.rows()).vertex;
  std::vector<bool> used(std::size_t(neutral_scan.V.rows()), false);
  for (Eigen::Index f = 0; f < neutral_scan.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) used[std::size_t(neutral_scan.F(f, k))] = true;
  const double away2 = o.away_from_face * ref.h * o.away_from_face * ref.h;
  std::vector<Eigen::Index> found;
  for (Eigen::Index i = 0; i < neutral_scan.V.rows(); ++i) {
    const Eigen::Vector3d p = neutral_scan.V.row(i).transpose();
    if (!used[std::size_t(i)] || border[std::size_t(i)] || (p - mouth).dot(up) <= 0) continue;
    if (near_face.nearest(p).second > away2) found.push_back(i);
  }
  ref.skull_found = int(found.size());
  if (ref.skull_found < o.min_points) return ref;
  const std::size_t keep = std::min(found.size(), std::size_t(std::max(1, o.max_points)));
  ref.skull.resize(Eigen::Index(keep), 3);
  for (std::size_t j = 0; j < keep; ++j)  // an even subsample, in the scan's own order
    ref.skull.row(Eigen::Index(j)) = neutral_scan.V.row(found[j * found.size() / keep]);
  ref.skull_scale = double(found.size()) / double(keep);
  return ref;
}

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

RobustFit stable_region_fit(const HeadReference& ref, const Eigen::MatrixXd& face) {
  if (face.rows() != ref.face.rows() || face.cols() != 3)
    throw Error("head motion: the capture has " + std::to_string(face.rows()) + " face vertices, the neutral " +
                std::to_string(ref.face.rows()) + ": both must be in template topology");
  return robust_procrustes(ref.face, face, ref.prior, 0.002 * ref.h);
}
}  // namespace

HeadMotion stable_region_motion(const HeadReference& ref, const Eigen::MatrixXd& face) {
  const auto t0 = Clock::now();
  const RobustFit fit = stable_region_fit(ref, face);
  HeadMotion m;
  m.T = fit.T;
  m.face_rms = fit.inlier_rms;
  m.ms = ms_since(t0);
  return m;
}

HeadMotion head_motion(const HeadReference& ref, const Eigen::MatrixXd& face, const geometry::MeshQuery& scan,
                       const HeadMotionOptions& o) {
  const auto t0 = Clock::now();
  // Phase 1, the face alone: the stable region, robustly (what an expression moved stops pulling).
  const RobustFit fit = stable_region_fit(ref, face);
  HeadMotion m;
  m.T = fit.T;
  m.face_rms = fit.inlier_rms;
  if (ref.skull.rows() == 0) {
    m.ms = ms_since(t0);
    return m;
  }

  // Phase 2, the skull's skin joins: Gauss-Newton on (small turn w about the face's centre c,
  // shift s), the face's weights held from phase 1, the skull's reweighted every round.
  const std::vector<bool>& border_face = scan.faces_touching_border();
  const Eigen::Vector3d c = face.colwise().mean().transpose();
  const double reach = o.reach * ref.h, min_sigma = o.min_sigma * ref.h;
  std::vector<double> residual;
  std::vector<Eigen::Vector3d> at, normal;
  for (m.iterations = 1; m.iterations <= o.max_iterations; ++m.iterations) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    // The face: |T(p) - q|^2, with dT(p) = w x (T(p) - c) + s.
    const Eigen::MatrixXd Y = m.T.apply(ref.face);
    for (Eigen::Index i = 0; i < Y.rows(); ++i) {
      const double w = fit.weights[i];
      if (!(w > 0)) continue;
      const Eigen::Vector3d y = Y.row(i).transpose() - c, r = Y.row(i).transpose() - face.row(i).transpose();
      Eigen::Matrix<double, 3, 6> J;
      J << 0, y.z(), -y.y(), 1, 0, 0,  //
          -y.z(), 0, y.x(), 0, 1, 0,   //
          y.y(), -y.x(), 0, 0, 0, 1;   // d(w x y)/dw = -[y]x
      H += w * J.transpose() * J;
      g += w * J.transpose() * r;
    }
    // The skull: ((T(x) - closest) . n)^2 against the capture's scan.
    residual.clear();
    at.clear();
    normal.clear();
    const Eigen::MatrixXd X = m.T.apply(ref.skull);
    for (Eigen::Index j = 0; j < X.rows(); ++j) {
      const Eigen::Vector3d x = X.row(j).transpose();
      const auto hit = scan.closest_point(x, reach);
      if (!hit || border_face[std::size_t(hit->face)]) continue;
      const auto& V = scan.V();
      const auto& F = scan.F();
      const Eigen::Vector3d a = V.row(F(hit->face, 0)).transpose(), b = V.row(F(hit->face, 1)).transpose(),
                            e = V.row(F(hit->face, 2)).transpose();
      Eigen::Vector3d n = (b - a).cross(e - a);
      if (!(n.norm() > 0)) continue;
      n.normalize();
      residual.push_back((x - hit->point).dot(n));
      at.push_back(x - c);
      normal.push_back(n);
    }
    m.skull_points = int(residual.size());
    if (m.skull_points < 6) break;
    std::vector<double> a(residual.size());
    std::transform(residual.begin(), residual.end(), a.begin(), [](double r) { return std::abs(r); });
    std::nth_element(a.begin(), a.begin() + long(a.size() / 2), a.end());
    const double sigma = std::max(min_sigma, 1.4826 * a[a.size() / 2]);
    double sq = 0, wsum = 0;
    for (std::size_t j = 0; j < residual.size(); ++j) {
      const double r = residual[j];
      const double w = o.skull_weight * ref.skull_scale * sigma * sigma / (sigma * sigma + r * r);
      Eigen::Matrix<double, 6, 1> J;
      J << at[j].cross(normal[j]), normal[j];
      H += w * J * J.transpose();
      g += w * J * r;
      sq += w * r * r;
      wsum += w;
    }
    m.skull_rms = std::sqrt(sq / wsum);
    const Eigen::Matrix<double, 6, 1> x = H.ldlt().solve(-g);
    if (!x.allFinite()) break;
    RigidTransform step;  // y -> R_w (y - c) + c + s
    const Eigen::Vector3d w = x.head<3>();
    if (w.norm() > 0) step.R = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    step.t = c - step.R * c + x.tail<3>();
    m.T = step.after(m.T);
    if (w.norm() * ref.h + x.tail<3>().norm() < 1e-5 * ref.h) break;  // 1 micrometre on a face
  }
  m.iterations = std::min(m.iterations, o.max_iterations);
  m.ms = ms_since(t0);
  return m;
}

}  // namespace facerig::align
