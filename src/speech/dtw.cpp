#include "speech/dtw.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/error.h"

namespace facerig::speech {

DtwPath dtw(const Eigen::MatrixXf& A, const Eigen::MatrixXf& B, const DtwOptions& o, const DtwPauses& pauses) {
  const int n = int(A.rows()), m = int(B.rows());
  if (n == 0 || m == 0) throw Error("dtw: an empty sequence");
  if (A.cols() != B.cols()) throw Error("dtw: the sequences have different feature sizes");
  const bool with_pauses = !pauses.a_may_pause.empty();
  if (with_pauses && (pauses.a_may_pause.size() != std::size_t(n) || pauses.b_pause_cost.size() != std::size_t(m)))
    throw Error("dtw: the pause vectors do not match the sequences' lengths");
  const int w = std::max(o.min_band, int(o.band * std::max(n, m)));
  // Row i covers j in [lo[i], hi[i]]: the band around j = i m / n, widened so that
  // consecutive rows overlap (a path exists).
  std::vector<int> lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double c = n > 1 ? double(i) * (m - 1) / (n - 1) : 0;
    lo[std::size_t(i)] = std::max(0, int(std::floor(c)) - w);
    hi[std::size_t(i)] = std::min(m - 1, int(std::ceil(c)) + w);
  }
  std::vector<std::size_t> offset(std::size_t(n) + 1, 0);
  for (int i = 0; i < n; ++i) offset[std::size_t(i) + 1] = offset[std::size_t(i)] + std::size_t(hi[std::size_t(i)] - lo[std::size_t(i)] + 1);
  std::vector<std::uint8_t> from(offset.back());  // 0 diagonal, 1 from (i-1, j), 2 from (i, j-1)
  constexpr double inf = std::numeric_limits<double>::infinity();
  std::vector<double> prev(std::size_t(m), inf), cur(std::size_t(m), inf);
  // Squared norms once: |a - b| = sqrt(|a|^2 + |b|^2 - 2 a.b).
  const Eigen::VectorXf a2 = A.rowwise().squaredNorm(), b2 = B.rowwise().squaredNorm();
  for (int i = 0; i < n; ++i) {
    std::fill(cur.begin(), cur.end(), inf);
    const int l = lo[std::size_t(i)], h = hi[std::size_t(i)];
    const Eigen::VectorXf dots = B.middleRows(l, h - l + 1) * A.row(i).transpose();
    for (int j = l; j <= h; ++j) {
      const double d = std::sqrt(std::max(0.0f, a2(i) + b2(j) - 2 * dots(j - l)));
      double best;
      std::uint8_t step;
      if (i == 0 && j == 0) {
        best = 2 * d;  // (as if arriving diagonally)
        step = 0;
      } else {
        const double diag = i > 0 && j > 0 ? prev[std::size_t(j - 1)] + 2 * d : inf;
        const double up = i > 0 ? prev[std::size_t(j)] + d : inf;
        // Staying on row i across B's row j: its distance, or B's pause where A may pause.
        const double hold = with_pauses && pauses.a_may_pause[std::size_t(i)] ? std::min(d, double(pauses.b_pause_cost[std::size_t(j)])) : d;
        const double left = j > 0 ? cur[std::size_t(j - 1)] + hold : inf;
        best = diag, step = 0;
        if (up < best) best = up, step = 1;
        if (left < best) best = left, step = 2;
      }
      cur[std::size_t(j)] = best;
      from[offset[std::size_t(i)] + std::size_t(j - l)] = step;
    }
    std::swap(prev, cur);
  }
  DtwPath path;
  path.cost = prev[std::size_t(m - 1)] / double(n + m);
  if (!std::isfinite(path.cost)) throw Error("dtw: no path inside the band (the sequences differ too much in length)");
  for (int i = n - 1, j = m - 1;;) {
    path.steps.emplace_back(i, j);
    if (i == 0 && j == 0) break;
    const std::uint8_t s = from[offset[std::size_t(i)] + std::size_t(j - lo[std::size_t(i)])];
    if (s == 0) --i, --j;
    else if (s == 1) --i;
    else --j;
  }
  std::reverse(path.steps.begin(), path.steps.end());
  return path;
}

}  // namespace facerig::speech
