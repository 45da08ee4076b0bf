#include "geometry/nearest_points.h"

#include <nanoflann.hpp>

namespace facerig::geometry {

struct NearestPoints::Tree {
  using Adaptor = nanoflann::KDTreeEigenMatrixAdaptor<Eigen::MatrixXd, 3>;
  Adaptor index;
  explicit Tree(const Eigen::MatrixXd& P) : index(3, std::cref(P), 16) {}
};

NearestPoints::NearestPoints(const Eigen::MatrixXd& P) : P_(P) {
  if (P_.rows() > 0) tree_ = std::make_unique<Tree>(P_);
}
NearestPoints::~NearestPoints() = default;

std::pair<Eigen::Index, double> NearestPoints::nearest(const Eigen::Vector3d& q) const {
  if (!tree_) return {-1, 0};
  Eigen::Index id = -1;
  double d2 = 0;
  tree_->index.query(q.data(), 1, &id, &d2);
  return {id, d2};
}

std::pair<Eigen::Index, double> NearestPoints::nearest_within(const Eigen::Vector3d& q, double max_d2) const {
  if (!tree_) return {-1, 0};
  Eigen::Index id = -1;
  double d2 = 0;
  nanoflann::KNNResultSet<double, Eigen::Index> result(1);
  result.init(&id, &d2);
  d2 = max_d2;  // the worst distance kept: nothing farther is visited
  tree_->index.index->findNeighbors(result, q.data(), nanoflann::SearchParams());
  if (result.size() == 0) return {-1, 0};
  return {id, d2};
}

std::vector<Eigen::Index> NearestPoints::k_nearest(const Eigen::Vector3d& q, int k) const {
  if (!tree_ || k <= 0) return {};
  const auto n = static_cast<std::size_t>(std::min<Eigen::Index>(k, P_.rows()));
  std::vector<Eigen::Index> ids(n);
  std::vector<double> d2(n);
  nanoflann::KNNResultSet<double, Eigen::Index> result(n);
  result.init(ids.data(), d2.data());
  tree_->index.index->findNeighbors(result, q.data(), nanoflann::SearchParams());
  ids.resize(result.size());
  return ids;
}

}  // namespace facerig::geometry
