// Nearest neighbours in a 3D point set (nanoflann kd-tree).
#pragma once
#include <Eigen/Core>
#include <memory>
#include <vector>

namespace facerig::geometry {

/// kd-tree over the rows of P (#P by 3). The points are copied.
class NearestPoints {
 public:
  explicit NearestPoints(const Eigen::MatrixXd& P);
  ~NearestPoints();
  NearestPoints(const NearestPoints&) = delete;
  NearestPoints& operator=(const NearestPoints&) = delete;

  /// Row of P nearest to q and the squared distance; -1 when P is empty.
  std::pair<Eigen::Index, double> nearest(const Eigen::Vector3d& q) const;
  /// The same among the rows within sqrt(max_d2) of q: -1 when none is (faster than
  /// nearest() for far queries: the search prunes at the bound from the start).
  std::pair<Eigen::Index, double> nearest_within(const Eigen::Vector3d& q, double max_d2) const;
  /// The k nearest rows, closest first.
  std::vector<Eigen::Index> k_nearest(const Eigen::Vector3d& q, int k) const;
  const Eigen::MatrixXd& points() const { return P_; }

 private:
  Eigen::MatrixXd P_;
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace facerig::geometry
