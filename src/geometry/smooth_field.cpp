#include "geometry/smooth_field.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <vector>

#include "core/error.h"
#include "geometry/laplacian.h"
#include "geometry/topology.h"

namespace facerig::geometry {

void smooth_field_precomputation(const Eigen::MatrixXi& F, Eigen::Index n, double mu, SmoothFieldData& data) {
  if (!(mu >= 0)) throw Error("smoothing strength must be 0 or more, got " + std::to_string(mu));
  data.mu = mu;
  if (mu == 0) return;
  // Interior rows only: a border vertex's ring is one-sided.
  const std::vector<bool> border = find_borders(F, n).vertex;
  const Eigen::SparseMatrix<double, Eigen::RowMajor> L = uniform_laplacian(F, n);
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (border[std::size_t(i)]) continue;
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(L, i); it; ++it)
      t.emplace_back(int(i), int(it.col()), it.value());
  }
  data.L.resize(n, n);
  data.L.setFromTriplets(t.begin(), t.end());
  data.Lt = data.L.transpose();
}

Eigen::MatrixXd smooth_field(const SmoothFieldData& data, const Eigen::MatrixXd& D) {
  if (data.mu == 0 || D.cols() == 0) return D;
  // Conjugate gradients on (I + mu L^T L) x = d, each column on its own (in parallel), from
  // x = d. The operator's eigenvalues lie in [1, 1 + 4 mu] (the uniform Laplacian's rows have
  // norm <= 2): at mu = 30 about 60 rounds bring the residual to 1e-7 of d, the precision of
  // the float32 a GLB stores. A factorisation of the two-ring system cost more than all the
  // rounds of a one-off transfer, and Eigen's many-column sparse product is slower per column
  // than one column at a time (measured: 10 ms a round for 18 columns against 0.13 for one).
  auto apply = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return x + data.mu * (data.Lt * (data.L * x)); };
  Eigen::MatrixXd X(D.rows(), D.cols());
  tbb::parallel_for(Eigen::Index(0), D.cols(), [&](Eigen::Index c) {
    const Eigen::VectorXd b = D.col(c);
    Eigen::VectorXd x = b;
    Eigen::VectorXd r = b - apply(x), p = r;
    double rr = r.squaredNorm();
    const double stop = 1e-14 * std::max(b.squaredNorm(), 1e-300);
    for (int it = 0; it < 1000 && rr > stop; ++it) {
      const Eigen::VectorXd Ap = apply(p);
      const double alpha = rr / p.dot(Ap);
      x += alpha * p;
      r -= alpha * Ap;
      const double rr_new = r.squaredNorm();
      p = r + (rr_new / rr) * p;
      rr = rr_new;
    }
    X.col(c) = x;
  });
  return X;
}

}  // namespace facerig::geometry
