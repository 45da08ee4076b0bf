#include "align/rigid.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.h"

namespace facerig::align {

Eigen::MatrixXd RigidTransform::apply(const Eigen::MatrixXd& V) const {
  return ((scale * V * R.transpose()).rowwise() + t.transpose()).eval();
}

RigidTransform RigidTransform::after(const RigidTransform& first) const {
  RigidTransform c;
  c.R = R * first.R;
  c.scale = scale * first.scale;
  c.t = scale * (R * first.t) + t;
  return c;
}

RigidTransform RigidTransform::inverse() const {
  RigidTransform inv;
  inv.R = R.transpose();
  inv.scale = 1.0 / scale;
  inv.t = -(inv.scale * (inv.R * t));
  return inv;
}

double RigidTransform::rotation_degrees() const {
  const double c = std::clamp((R.trace() - 1) / 2, -1.0, 1.0);
  return std::acos(c) * 180.0 / std::numbers::pi;
}

Eigen::Matrix3d kabsch_rotation(const Eigen::Matrix3d& H) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  // A reflection would fit a mirrored face: keep det(R) = +1.
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  return svd.matrixV() * D * svd.matrixU().transpose();
}

RigidTransform weighted_procrustes(const Eigen::MatrixXd& P, const Eigen::MatrixXd& Q, const Eigen::VectorXd& w_in,
                                   bool with_scale) {
  if (P.rows() != Q.rows() || P.cols() != 3 || Q.cols() != 3)
    throw Error("procrustes: point sets must both be #N by 3 (got " + std::to_string(P.rows()) + " and " +
                std::to_string(Q.rows()) + " rows)");
  const Eigen::VectorXd w = w_in.size() ? w_in : Eigen::VectorXd::Ones(P.rows());
  if (w.size() != P.rows()) throw Error("procrustes: one weight per point is needed");
  const double W = w.sum();
  if (!(W > 0) || P.rows() < 3) throw Error("procrustes: needs at least 3 points with positive weight");
  const Eigen::RowVector3d mp = (w.transpose() * P) / W, mq = (w.transpose() * Q) / W;
  const Eigen::MatrixXd A = P.rowwise() - mp, B = Q.rowwise() - mq;
  const Eigen::Matrix3d H = A.transpose() * w.asDiagonal() * B;  // sum w a b^T
  RigidTransform T;
  T.R = kabsch_rotation(H);
  if (with_scale) {
    const double var = (A.array().square().rowwise().sum().matrix().transpose() * w)(0) / W;
    T.scale = var > 0 ? (T.R * H).trace() / W / var : 1.0;  // tr(R H) = tr(D S), S the singular values
  }
  T.t = mq.transpose() - T.scale * (T.R * mp.transpose());
  return T;
}

RobustFit robust_procrustes(const Eigen::MatrixXd& P, const Eigen::MatrixXd& Q, const Eigen::VectorXd& prior_in,
                            double min_sigma, int max_iterations) {
  const Eigen::VectorXd prior = prior_in.size() ? prior_in : Eigen::VectorXd::Ones(P.rows());
  RobustFit fit;
  fit.weights = prior;
  for (fit.iterations = 1; fit.iterations <= max_iterations; ++fit.iterations) {
    const RigidTransform T = weighted_procrustes(P, Q, fit.weights);
    const Eigen::VectorXd r = (T.apply(P) - Q).rowwise().norm();
    std::vector<double> rs;
    for (Eigen::Index i = 0; i < r.size(); ++i)
      if (prior[i] > 0) rs.push_back(r[i]);
    std::nth_element(rs.begin(), rs.begin() + long(rs.size() / 2), rs.end());
    const double sigma = std::max(min_sigma, 1.4826 * rs[rs.size() / 2]);
    for (Eigen::Index i = 0; i < r.size(); ++i)
      fit.weights[i] = prior[i] * sigma * sigma / (sigma * sigma + r[i] * r[i]);
    const double change = (T.R - fit.T.R).norm() + (T.t - fit.T.t).norm();
    fit.T = T;
    if (fit.iterations > 1 && change < 1e-9) break;
  }
  const Eigen::VectorXd r = (fit.T.apply(P) - Q).rowwise().norm();
  fit.inlier_rms = std::sqrt((fit.weights.array() * r.array().square()).sum() / fit.weights.sum());
  return fit;
}

}  // namespace facerig::align
