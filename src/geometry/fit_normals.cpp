#include "geometry/fit_normals.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "core/error.h"

namespace facerig::geometry {

Eigen::MatrixXd fit_normals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& T, double mu) {
  const Eigen::Index n = V.rows();
  // Each undirected edge once.
  std::vector<std::pair<int, int>> edges;
  edges.reserve(std::size_t(F.rows()) * 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  double l = 0;
  for (const auto& [a, b] : edges) l += (V.row(a) - V.row(b)).norm();
  l = edges.empty() ? 1 : l / double(edges.size());

  std::vector<Eigen::Triplet<double>> trip;
  std::vector<double> rhs;
  trip.reserve(edges.size() * 2 + std::size_t(n));
  int row = 0;
  for (const auto& [a, b] : edges) {
    const Eigen::Vector3d ta = T.row(a).transpose(), tb = T.row(b).transpose();
    if (ta.squaredNorm() == 0 || tb.squaredNorm() == 0) continue;
    const Eigen::Vector3d m = (ta + tb).normalized();
    // (x_b - x_a) . m + h_b (t_b . m) - h_a (t_a . m) = 0
    trip.emplace_back(row, b, tb.dot(m));
    trip.emplace_back(row, a, -ta.dot(m));
    rhs.push_back(-(V.row(b) - V.row(a)).dot(m.transpose()));
    ++row;
  }
  const double w = std::sqrt(mu) / l;
  for (Eigen::Index i = 0; i < n; ++i) {
    // Vertices without a target stay put (a stiff row); the others are held by mu.
    trip.emplace_back(row, int(i), T.row(i).squaredNorm() == 0 ? 1e3 : w);
    rhs.push_back(0);
    ++row;
  }
  Eigen::SparseMatrix<double> A(row, n);
  A.setFromTriplets(trip.begin(), trip.end());
  const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(rhs.data(), Eigen::Index(rhs.size()));
  const Eigen::SparseMatrix<double> AtA = A.transpose() * A;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(AtA);
  if (solver.info() != Eigen::Success) throw Error("fit_normals: the system could not be factorised");
  const Eigen::VectorXd h = solver.solve(A.transpose() * b);
  Eigen::MatrixXd out = V;
  for (Eigen::Index i = 0; i < n; ++i) out.row(i) += h[i] * T.row(i);
  return out;
}

}  // namespace facerig::geometry
