// Rigid alignment of corresponding points: weighted Procrustes (Kabsch / Umeyama), and a
// robust variant that down-weights points an expression moved.
#pragma once
#include <Eigen/Core>

namespace facerig::align {

/// x -> scale * R x + t.
struct RigidTransform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1.0;

  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return scale * (R * p) + t; }
  /// Every row of V (#V by 3).
  Eigen::MatrixXd apply(const Eigen::MatrixXd& V) const;
  /// this after `first`: x -> this(first(x)).
  RigidTransform after(const RigidTransform& first) const;
  RigidTransform inverse() const;
  double rotation_degrees() const;  // angle of R
};

/// The rotation R (det +1) minimising sum_i w_i |R a_i - b_i|^2, from H = sum_i w_i a_i b_i^T
/// (3 by 3; Kabsch: H = U S V^T, R = V diag(1, 1, det(V U^T)) U^T).
Eigen::Matrix3d kabsch_rotation(const Eigen::Matrix3d& H);

/// The transform T minimising sum_i w_i |T(P_i) - Q_i|^2. P, Q #N by 3 corresponding rows,
/// w #N non-negative weights (empty: all 1). With `with_scale`, a uniform scale too.
RigidTransform weighted_procrustes(const Eigen::MatrixXd& P, const Eigen::MatrixXd& Q,
                                   const Eigen::VectorXd& w = Eigen::VectorXd(), bool with_scale = false);

struct RobustFit {
  RigidTransform T;
  Eigen::VectorXd weights;  // #N final weights (prior times robust weight)
  double inlier_rms = 0;    // weighted RMS residual after the fit
  int iterations = 0;
};

/// Iteratively reweighted Procrustes: starting from `prior` weights (empty: all 1), each
/// round fits, then weights each point by prior * sigma^2 / (sigma^2 + r^2) (Geman-McClure)
/// with sigma = max(`min_sigma`, 1.4826 * median residual), so points an expression moved
/// stop pulling the head. Stops when the transform changes by less than 1e-9.
RobustFit robust_procrustes(const Eigen::MatrixXd& P, const Eigen::MatrixXd& Q,
                            const Eigen::VectorXd& prior = Eigen::VectorXd(), double min_sigma = 1e-3,
                            int max_iterations = 20);

}  // namespace facerig::align
