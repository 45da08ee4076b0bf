#include "transfer/transfer.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <chrono>
#include <cmath>

#include "align/generalised_procrustes.h"
#include "align/rigid.h"
#include "core/error.h"
#include "align/stable_region.h"

namespace facerig::transfer {

Method parse_method(const std::string& text) {
  if (text == "bbox") return Method::bbox;
  if (text == "deformation") return Method::deformation;
  if (text == "none") return Method::none;
  throw Error("unknown transfer method \"" + text + "\": use deformation, bbox or none");
}

namespace {

// Sumner & Popovic's frame of a triangle: two edges and the scaled normal as columns.
Eigen::Matrix3d triangle_frame(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, Eigen::Index t) {
  const Eigen::Vector3d a = V.row(F(t, 0)), b = V.row(F(t, 1)), c = V.row(F(t, 2));
  const Eigen::Vector3d e1 = b - a, e2 = c - a, n = e1.cross(e2);
  Eigen::Matrix3d E;
  E.col(0) = e1;
  E.col(1) = e2;
  E.col(2) = n / std::sqrt(std::max(n.norm(), 1e-300));
  return E;
}

}  // namespace

TransferResult transfer_shapes(const rig::Rig& base, const Mesh& target, Method method) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const Eigen::MatrixXd& B = base.neutral.V;
  const Eigen::MatrixXi& F = base.neutral.F;
  if (target.V.rows() != B.rows())
    throw Error("transfer: the target has " + std::to_string(target.V.rows()) + " vertices, the base " +
                std::to_string(B.rows()) + ": put it into template correspondence first");
  if (target.F.rows() && target.F != F) throw Error("transfer: the target's triangles differ from the base's template");
  // Units: the base's shapes in its units, the target's result in the target's.
  const double base_mm = base.neutral.units.empty() ? 1.0 : metres_per_unit(base.neutral.units) * 1000;
  const double target_mm = target.units.empty() ? base_mm : metres_per_unit(target.units) * 1000;
  const Eigen::MatrixXd T = target.V * (target_mm / base_mm);  // target in base units
  // Target -> base frame, rigid (the size difference is what the methods adapt to).
  const align::RigidTransform A = align::weighted_procrustes(T, B);
  const Eigen::MatrixXd Ta = A.apply(T);
  const Eigen::Matrix3d back = A.R.transpose();  // displacements: base frame -> target frame
  const double size_ratio = align::centroid_size(Ta) / align::centroid_size(B);

  TransferResult out;
  out.report["method"] = method == Method::bbox ? "bbox" : method == Method::deformation ? "deformation" : "none";
  out.report["alignment"] = {{"rotation_deg", A.rotation_degrees()}, {"rms", std::sqrt((Ta - B).rowwise().squaredNorm().mean())}};
  out.report["size_ratio"] = size_ratio;

  if (method == Method::none) {
    for (const auto& s : base.shapes) out.shapes.push_back({s.name, Eigen::MatrixXd::Zero(B.rows(), 3)});
    return out;
  }
  if (method == Method::bbox) {
    const auto bt = bounds(Ta), bb = bounds(B);
    Eigen::RowVector3d s;
    for (int k = 0; k < 3; ++k) s[k] = (bt(1, k) - bt(0, k)) / std::max(bb(1, k) - bb(0, k), 1e-300);
    out.report["bbox_scale"] = {s[0], s[1], s[2]};
    for (const auto& sh : base.shapes) {
      const Eigen::MatrixXd D = (sh.D.array().rowwise() * s.array()).matrix() * back.transpose();
      out.shapes.push_back({sh.name, D * (base_mm / target_mm)});
    }
    out.report["ms"] = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return out;
  }

  // Deformation transfer. Unknown: the displacement d (#V by 3) of the aligned target.
  // Energy: sum over triangles and their three edges (i, j) of |d_j - d_i - g_ij|^2 with
  // g_ij = (Q_t - I)(x_j - x_i), x the aligned target: the edges of the deformed target
  // should be the base's deformation applied to the target's own edges.
  const Eigen::Index n = B.rows(), nf = F.rows();
  std::vector<Eigen::Matrix3d> base_frame_inv(static_cast<std::size_t>(nf));
  // Slivers (quality q = 4 sqrt3 area / sum of squared edges near 0) have gradients that blow
  // up on another face's edges: their edges weigh (q / 0.1)^2 when q < 0.1. Any positive
  // weights keep the method exact where every edge can be matched (the base itself, scaled
  // and rotated copies); a degenerate base triangle (no frame) keeps its edges (Q = I).
  std::vector<bool> usable(static_cast<std::size_t>(nf), true);
  std::vector<double> weight(static_cast<std::size_t>(nf), 1.0);
  for (Eigen::Index t = 0; t < nf; ++t) {
    const Eigen::Matrix3d E = triangle_frame(B, F, t);
    const double area = 0.5 * E.col(0).cross(E.col(1)).norm();
    const double edges2 = E.col(0).squaredNorm() + E.col(1).squaredNorm() + (E.col(1) - E.col(0)).squaredNorm();
    const double q = edges2 > 0 ? 4 * std::sqrt(3.0) * area / edges2 : 0;
    usable[std::size_t(t)] = q > 1e-6;
    weight[std::size_t(t)] = std::min(1.0, (q / 0.1) * (q / 0.1));
    base_frame_inv[std::size_t(t)] = usable[std::size_t(t)] ? Eigen::Matrix3d(E.inverse()) : Eigen::Matrix3d::Zero();
  }
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(std::size_t(nf) * 12 + 1);
  static const int edges[3][2] = {{0, 1}, {1, 2}, {2, 0}};
  for (Eigen::Index t = 0; t < nf; ++t)
    for (const auto& e : edges) {
      const int i = F(t, e[0]), j = F(t, e[1]);
      const double wt = weight[std::size_t(t)];
      trip.emplace_back(i, i, wt);
      trip.emplace_back(j, j, wt);
      trip.emplace_back(i, j, -wt);
      trip.emplace_back(j, i, -wt);
    }
  // The energy ignores translation: a penalty on d_0 picks one solution (it does not move
  // the minimum, every edge term is translation-free); the shift below sets the real one.
  trip.emplace_back(0, 0, 1.0);
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(trip.begin(), trip.end());
  const auto t_factor = Clock::now();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
  if (solver.info() != Eigen::Success) throw Error("transfer: the deformation system cannot be factorised");
  const double factor_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_factor).count();
  const Eigen::VectorXd w = align::stable_region_weights(B);
  const double W = w.sum();
  for (const auto& sh : base.shapes) {
    const Eigen::MatrixXd Bk = B + sh.D;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 3);
    for (Eigen::Index t = 0; t < nf; ++t) {
      if (!usable[std::size_t(t)]) continue;
      Eigen::Matrix3d Q = triangle_frame(Bk, F, t) * base_frame_inv[std::size_t(t)];
      if (!Q.allFinite()) continue;
      Q -= Eigen::Matrix3d::Identity();
      for (const auto& e : edges) {
        const int i = F(t, e[0]), j = F(t, e[1]);
        const Eigen::RowVector3d g = weight[std::size_t(t)] * (Q * (Ta.row(j) - Ta.row(i)).transpose()).transpose();
        rhs.row(j) += g;
        rhs.row(i) -= g;
      }
    }
    Eigen::MatrixXd d = solver.solve(rhs);
    // Translation: the stable region moves as the base's does, at the target's size.
    const Eigen::RowVector3d want = size_ratio * (w.transpose() * sh.D) / W;
    const Eigen::RowVector3d have = (w.transpose() * d) / W;
    d.rowwise() += want - have;
    out.shapes.push_back({sh.name, d * back.transpose() * (base_mm / target_mm)});
  }
  out.report["factor_ms"] = factor_ms;
  out.report["ms"] = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return out;
}

}  // namespace facerig::transfer
