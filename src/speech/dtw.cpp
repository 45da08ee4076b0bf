#include "speech/dtw.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/error.h"

namespace facerig::speech {

namespace {

// Where each row's cells of the band [lo[i], hi[i]] begin in a flat array (#rows + 1).
std::vector<std::size_t> band_offsets(const std::vector<int>& lo, const std::vector<int>& hi) {
  std::vector<std::size_t> offset(lo.size() + 1, 0);
  for (std::size_t i = 0; i < lo.size(); ++i) offset[i + 1] = offset[i] + std::size_t(hi[i] - lo[i] + 1);
  return offset;
}

// The slope-constrained recursion (DtwOptions::max_run = K >= 2). A path arrives at (i, j) by a
// diagonal step, or by a run: from (i - 1, j - k) diagonally into (i, j - k + 1), then along row
// i to j (k = 2..K), or the same down column j; each cell's distance counted as in the
// symmetric pattern (twice on a diagonal step, once on a straight one). At a row where A may
// pause, a straight step along it is free of the limit (at the pause's cost where lower). The
// band's rows are kept K + 1 at a time.
DtwPath dtw_constrained(const Eigen::MatrixXf& A, const Eigen::MatrixXf& B, const std::vector<int>& lo,
                        const std::vector<int>& hi, int K, const DtwPauses& pauses) {
  const int n = int(A.rows()), m = int(B.rows());
  const bool with_pauses = !pauses.a_may_pause.empty();
  constexpr double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::size_t> offset = band_offsets(lo, hi);
  // Moves: 0 diagonal; 1..K-1 a run of k = move + 1 along the row; K..2K-2 one down the column
  // (k = move - K + 2); 2K - 1 a held pause (one step along the row).
  std::vector<std::uint8_t> from(offset.back());
  const int ring = K + 1;
  std::vector<std::vector<double>> D(static_cast<std::size_t>(ring)), d(static_cast<std::size_t>(ring));
  const Eigen::VectorXf a2 = A.rowwise().squaredNorm(), b2 = B.rowwise().squaredNorm();
  auto at = [&](const std::vector<std::vector<double>>& buf, int i, int j) {
    if (i < 0 || j < lo[std::size_t(i)] || j > hi[std::size_t(i)]) return inf;
    return buf[std::size_t(i % ring)][std::size_t(j - lo[std::size_t(i)])];
  };
  for (int i = 0; i < n; ++i) {
    const int l = lo[std::size_t(i)], h = hi[std::size_t(i)];
    auto& Di = D[std::size_t(i % ring)];
    auto& di = d[std::size_t(i % ring)];
    Di.assign(std::size_t(h - l + 1), inf);
    di.resize(std::size_t(h - l + 1));
    const Eigen::VectorXf dots = B.middleRows(l, h - l + 1) * A.row(i).transpose();
    for (int j = l; j <= h; ++j) di[std::size_t(j - l)] = std::sqrt(std::max(0.0f, a2(i) + b2(j) - 2 * dots(j - l)));
    const bool may_pause = with_pauses && pauses.a_may_pause[std::size_t(i)];
    for (int j = l; j <= h; ++j) {
      const double dij = di[std::size_t(j - l)];
      double best = inf;
      int move = 0;
      if (i == 0 && j == 0) {
        best = 2 * dij;
      } else {
        best = at(D, i - 1, j - 1) + 2 * dij;
        double along = dij;  // the run's cells on row i after its diagonal entry
        for (int k = 2; k <= K && j - k + 1 >= l; ++k) {
          const double entry = at(d, i, j - k + 1);
          const double c = at(D, i - 1, j - k) + 2 * entry + along;
          if (c < best) best = c, move = k - 1;
          along += entry;
        }
        double down = dij;
        for (int k = 2; k <= K && i - k + 1 >= 0; ++k) {
          const double entry = at(d, i - k + 1, j);
          const double c = at(D, i - k, j - 1) + 2 * entry + down;
          if (c < best) best = c, move = K + k - 2;
          down += entry;
        }
        if (may_pause && j > l) {
          const double c = Di[std::size_t(j - 1 - l)] + std::min(dij, double(pauses.b_pause_cost[std::size_t(j)]));
          if (c < best) best = c, move = 2 * K - 1;
        }
      }
      Di[std::size_t(j - l)] = best;
      from[offset[std::size_t(i)] + std::size_t(j - l)] = std::uint8_t(move);
    }
  }
  DtwPath path;
  path.cost = at(D, n - 1, m - 1) / double(n + m);
  if (!std::isfinite(path.cost))
    throw Error("dtw: no path inside the band and the slope limit (the sequences differ too much in length)");
  for (int i = n - 1, j = m - 1;;) {
    path.steps.emplace_back(i, j);
    if (i == 0 && j == 0) break;
    const int move = from[offset[std::size_t(i)] + std::size_t(j - lo[std::size_t(i)])];
    if (move == 0) {
      --i, --j;
    } else if (move < K) {  // a run of k along row i: cells j - 1 .. j - k + 1, then (i - 1, j - k)
      for (int q = 1; q < move + 1; ++q) path.steps.emplace_back(i, j - q);
      j -= move + 1, --i;
    } else if (move < 2 * K - 1) {
      const int k = move - K + 2;
      for (int q = 1; q < k; ++q) path.steps.emplace_back(i - q, j);
      i -= k, --j;
    } else {
      --j;
    }
  }
  std::reverse(path.steps.begin(), path.steps.end());
  return path;
}

}  // namespace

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
  if (o.max_run >= 2) return dtw_constrained(A, B, lo, hi, o.max_run, pauses);
  const std::vector<std::size_t> offset = band_offsets(lo, hi);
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
