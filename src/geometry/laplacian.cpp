#include "geometry/laplacian.h"

#include <algorithm>

#include "geometry/topology.h"

namespace facerig::geometry {

std::vector<std::vector<int>> unique_rings(const Eigen::MatrixXi& F, Eigen::Index n) {
  std::vector<std::vector<int>> rings = vertex_rings(F, n);
  for (auto& r : rings) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  return rings;
}

Eigen::SparseMatrix<double> uniform_laplacian(const Eigen::MatrixXi& F, Eigen::Index n) {
  const std::vector<std::vector<int>> ring = unique_rings(F, n);
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& r = ring[std::size_t(i)];
    t.emplace_back(int(i), int(i), 1.0);
    for (int j : r) t.emplace_back(int(i), j, -1.0 / double(r.size()));
  }
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(t.begin(), t.end());
  return L;
}

Eigen::VectorXd laplacian_norms(const Eigen::SparseMatrix<double>& L, const Eigen::MatrixXd& D) {
  return (L * D).rowwise().norm();
}

}  // namespace facerig::geometry
