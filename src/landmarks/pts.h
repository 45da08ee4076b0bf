// 300-W .pts files: 2D landmarks in pixels (x right, y down, 1-based as 300-W writes them).
#pragma once
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace facerig::landmarks {

struct Points2D {
  Eigen::MatrixX2d P;       // #points by 2, pixel coordinates as in the file (1-based)
  std::vector<int> ibug;    // iBUG-68 number of each row: 1..68, or 18..68 for 51 points
};

/// Parses "version: 1 / n_points: N / { x y ... }". Only 68 or 51 points are accepted;
/// any other count is refused with the count in the message.
Points2D parse_pts(std::string_view text, const std::string& source);
Points2D read_pts(const std::filesystem::path& path);

}  // namespace facerig::landmarks
