// Dynamic time warping (Sakoe and Chiba 1978): the monotonic alignment of two feature
// sequences with the least total distance, inside a band around their diagonal.
#pragma once
#include <Eigen/Core>
#include <utility>
#include <vector>

namespace facerig::speech {

struct DtwOptions {
  /// Half-width of the Sakoe-Chiba band around the line from (0, 0) to (#A, #B), as a fraction
  /// of the longer sequence, and at least `min_band` frames.
  double band = 0.2;
  int min_band = 60;
  /// Slope constraint (Sakoe and Chiba's P = 1 / (max_run - 1)): at most this many rows of one
  /// sequence paired with a row of the other in a row, so neither can pass over a stretch of
  /// the other (the local tempo stays within [1 / max_run, max_run]); a pause (DtwPauses) is
  /// held without limit. 0: no constraint (runs of any length).
  int max_run = 0;
};

struct DtwPath {
  std::vector<std::pair<int, int>> steps;  // (i, j) from (0, 0) to (#A - 1, #B - 1)
  double cost = 0;                         // mean distance along the path
};

/// A pause that B holds and A does not (a speaker stopping between two words where the
/// synthetic voice runs on): at the rows of A where `a_may_pause` is true, the path may stay on
/// that row across B's rows at `b_pause_cost[j]` instead of the rows' distance (infinite where B
/// holds no pause). Empty vectors: no pauses.
struct DtwPauses {
  std::vector<bool> a_may_pause;    // #A
  std::vector<float> b_pause_cost;  // #B
};

/// Aligns the rows of A (#A by d) with the rows of B (#B by d), distance Euclidean, with the
/// symmetric step pattern (a diagonal step counts its distance twice, so a straight path is
/// not favoured over a bent one). Throws for empty inputs, different d or pause vectors of
/// the wrong length.
DtwPath dtw(const Eigen::MatrixXf& A, const Eigen::MatrixXf& B, const DtwOptions& options = {}, const DtwPauses& pauses = {});

}  // namespace facerig::speech
