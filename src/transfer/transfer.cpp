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
#include "geometry/laplacian.h"
#include "geometry/smooth_field.h"

namespace facerig::transfer {

Method parse_method(const std::string& text) {
  if (text == "bbox") return Method::bbox;
  if (text == "deformation") return Method::deformation;
  if (text == "none") return Method::none;
  if (text == "copy") return Method::copy;
  throw Error("unknown transfer method \"" + text + "\": use deformation, bbox, copy or none");
}

TransferOptions::AnchorScale parse_anchor_scale(const std::string& text) {
  if (text == "bbox") return TransferOptions::AnchorScale::bbox;
  if (text == "uniform") return TransferOptions::AnchorScale::uniform;
  throw Error("unknown anchor scale \"" + text + "\": use bbox or uniform");
}

std::string anchor_scale_name(TransferOptions::AnchorScale scale) {
  return scale == TransferOptions::AnchorScale::bbox ? "bbox" : "uniform";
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


// Deformation transfer of `shapes` (base frame and units) onto Ta (the target aligned to the
// base B): the displacements, in the base frame.
std::vector<Eigen::MatrixXd> deformation_transfer(const Eigen::MatrixXd& B, const Eigen::MatrixXi& F,
                                                  const Eigen::MatrixXd& Ta, const std::vector<MorphTarget>& shapes,
                                                  const Eigen::RowVector3d& scale, double anchor,
                                                  nlohmann::ordered_json& report) {
  // Deformation transfer. Unknown: the displacement d (#V by 3) of the aligned target.
  // Energy: sum over triangles and their three edges (i, j) of |d_j - d_i - g_ij|^2 with
  // g_ij = (Q_t - I)(x_j - x_i), x the aligned target: the edges of the deformed target
  // should be the base's deformation applied to the target's own edges.
  using Clock = std::chrono::steady_clock;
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
  // The anchor: anchor * |d_i - S D_i|^2 at every vertex, S D the base's displacement at the
  // target's size (per axis, the bounding boxes' ratios; or the centroid sizes'). The edge terms
  // leave the field's low frequencies (a drift integrated along the lips, translation) nearly
  // free; the anchor holds those, the gradients keep the local adaptation. Both terms agree on
  // the base and on scaled, turned copies: still exact there.
  // Without it the energy ignores translation: a penalty on d_0 picks one solution (it does not
  // move the minimum, every edge term is translation-free); the shift below sets the real one.
  if (anchor > 0)
    for (Eigen::Index i = 0; i < n; ++i) trip.emplace_back(int(i), int(i), anchor);
  else
    trip.emplace_back(0, 0, 1.0);
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(trip.begin(), trip.end());
  const auto t_factor = Clock::now();
  std::vector<Eigen::MatrixXd> result;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
  if (solver.info() != Eigen::Success) throw Error("transfer: the deformation system cannot be factorised");
  report["factor_ms"] = std::chrono::duration<double, std::milli>(Clock::now() - t_factor).count();
  const Eigen::VectorXd w = align::stable_region_weights(B);
  const double W = w.sum();
  for (const auto& sh : shapes) {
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
    const Eigen::MatrixXd sD = (sh.D.array().rowwise() * scale.array()).matrix();
    if (anchor > 0) rhs += anchor * sD;
    Eigen::MatrixXd d = solver.solve(rhs);
    if (anchor == 0) {
      // Translation: the stable region moves as the base's does, at the target's size.
      const Eigen::RowVector3d want = (w.transpose() * sD) / W;
      const Eigen::RowVector3d have = (w.transpose() * d) / W;
      d.rowwise() += want - have;
    }
    result.push_back(std::move(d));
  }
  return result;
}

// Mean |L d| in millimetres: how crinkled a displacement field is.
double roughness_mm(const Eigen::SparseMatrix<double>& L, const Eigen::MatrixXd& D, double mm) {
  return geometry::laplacian_norms(L, D).mean() * mm;
}

}  // namespace

TransferResult transfer_shapes(const rig::Rig& base, const Mesh& target, Method method) {
  TransferOptions o;
  o.method = method;
  return transfer_shapes(base, target, o);
}

TransferResult transfer_shapes(const rig::Rig& base, const Mesh& target, const TransferOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const Method method = options.method;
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
  out.report["method"] = method == Method::bbox ? "bbox" : method == Method::deformation ? "deformation" : method == Method::copy ? "copy" : "none";
  out.report["alignment"] = {{"rotation_deg", A.rotation_degrees()}, {"rms", std::sqrt((Ta - B).rowwise().squaredNorm().mean())}};
  out.report["size_ratio"] = size_ratio;
  if (method == Method::none) {
    for (const auto& s : base.shapes) out.shapes.push_back({s.name, Eigen::MatrixXd::Zero(B.rows(), 3)});
    return out;
  }

  // 1. The base's shapes, low-passed: its noise is not the expression.
  const auto t_smooth = Clock::now();
  geometry::SmoothFieldData smooth;
  geometry::smooth_field_precomputation(F, B.rows(), options.smoothing, smooth);
  std::vector<MorphTarget> shapes;
  {
    // All shapes in one call: the filter's rounds then serve every column at once.
    const Eigen::Index n = B.rows();
    Eigen::MatrixXd all(n, 3 * Eigen::Index(base.shapes.size()));
    for (std::size_t k = 0; k < base.shapes.size(); ++k) all.middleCols(3 * Eigen::Index(k), 3) = base.shapes[k].D;
    all = geometry::smooth_field(smooth, all);
    for (std::size_t k = 0; k < base.shapes.size(); ++k)
      shapes.push_back({base.shapes[k].name, all.middleCols(3 * Eigen::Index(k), 3)});
  }
  out.report["smoothing"] = options.smoothing;
  out.report["smooth_ms"] = std::chrono::duration<double, std::milli>(Clock::now() - t_smooth).count();

  // 2. The shapes on the target, in the base's frame and units.
  std::vector<Eigen::MatrixXd> moved;
  const auto bt = bounds(Ta), bb = bounds(B);
  Eigen::RowVector3d bbox_scale;
  for (int k = 0; k < 3; ++k) bbox_scale[k] = (bt(1, k) - bt(0, k)) / std::max(bb(1, k) - bb(0, k), 1e-300);
  if (method == Method::bbox || method == Method::copy) {
    const Eigen::RowVector3d s = method == Method::bbox ? bbox_scale : Eigen::RowVector3d::Ones();
    out.report["bbox_scale"] = {s[0], s[1], s[2]};
    for (const auto& sh : shapes) moved.push_back((sh.D.array().rowwise() * s.array()).matrix());
  } else {
    // The anchor's size: the paper's per-axis scaling, or one ratio (TransferOptions::anchor_scale).
    const bool per_axis = options.anchor_scale == TransferOptions::AnchorScale::bbox;
    const Eigen::RowVector3d s = per_axis ? bbox_scale : Eigen::RowVector3d::Constant(size_ratio);
    out.report["anchor_scale"] = {{"kind", anchor_scale_name(options.anchor_scale)}, {"scale", {s[0], s[1], s[2]}}};
    moved = deformation_transfer(B, F, Ta, shapes, s, options.anchor, out.report);
  }

  // 3. Back into the target's frame and units; the roughness of each shape for the report.
  const Eigen::SparseMatrix<double> L = geometry::uniform_laplacian(F, B.rows());
  nlohmann::ordered_json rough = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < moved.size(); ++k) {
    const Eigen::MatrixXd D = moved[k] * back.transpose() * (base_mm / target_mm);
    rough[base.shapes[k].name] = {{"base", roughness_mm(L, base.shapes[k].D, base_mm)},
                                  {"base_smoothed", roughness_mm(L, shapes[k].D, base_mm)},
                                  {"transferred", roughness_mm(L, D, target_mm)}};
    out.shapes.push_back({base.shapes[k].name, D});
  }
  out.report["roughness_mm"] = rough;
  out.report["ms"] = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return out;
}

}  // namespace facerig::transfer
