// iBUG-68 points in 3D and their conversion into facerig-48 by the construction rules
// of shared/design/landmarks-48.md.
#pragma once
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "landmarks/facerig48.h"

namespace facerig::geometry {
class MeshQuery;
}

namespace facerig::landmarks {

/// iBUG-68 points by name, numbered as 300-W and every file and doc number them (1-based: the
/// one index base in facerig; ibug_index gives the 0-based array slot).
namespace ibug {
inline constexpr int kCount = 68;
inline constexpr int kJawFirst = 1, kChin = 9, kJawLast = 17;  // the jaw line, right ear to left
inline constexpr int kNoseBridge = 28, kNoseTip = 31;
inline constexpr int kEyeOuterR = 37, kEyeOuterL = 46;  // the subject's right and left
/// Whether point `number` is on the jaw line (an outline, marked by eye).
constexpr bool on_jaw_line(int number) { return number >= kJawFirst && number <= kJawLast; }
/// The features an annotator marks as one (300-W's own grouping): the right and left brow
/// (18-22, 23-27), the nose's bridge and base (28-31, 32-36), the right and left eye (37-42,
/// 43-48), the outer and inner lips (49-60, 61-68). The jaw line (an outline) is in none: -1.
inline constexpr int kFeatureCount = 8;
inline constexpr std::array<const char*, kFeatureCount> kFeatureNames = {
    "brow_r", "brow_l", "nose_bridge", "nose_base", "eye_r", "eye_l", "lips_outer", "lips_inner"};
constexpr int feature_of(int number) {
  constexpr int last[kFeatureCount] = {22, 27, 31, 36, 42, 48, 60, 68};
  if (number <= kJawLast || number > kCount) return -1;
  int g = 0;
  while (number > last[g]) ++g;
  return g;
}
/// The 0-based slot of iBUG number `number` in 68-point arrays.
constexpr std::size_t ibug_index(int number) { return std::size_t(number - 1); }
}  // namespace ibug

/// Up to 68 points; points[k] is iBUG number k + 1 (1-based in files and docs).
struct Ibug68 {
  std::array<std::optional<Eigen::Vector3d>, 68> points;
  std::size_t count() const;
};

/// Parses "N x y z" lines (N the iBUG number 1..68), '#' starting a comment line.
Ibug68 parse_ibug68(std::string_view text, const std::string& source);
Ibug68 read_ibug68(const std::filesystem::path& path);

/// How each of the 48 points was found.
enum class Construction { given, ray, closest };

struct Conversion {
  Landmarks landmarks;
  std::array<Construction, kCount> how{};
  Landmarks guide;                   // G of each constructed point (the given ones: the point itself)
  Eigen::Vector3d out = Eigen::Vector3d::UnitZ();  // z, the rays' opposite direction (out of the face)
  double h = 0;                      // |N - C|, the face size the guides are measured in
};

/// The 48 landmarks: iBUG points taken as given, constructed points by a frontal ray
/// from G + 2h z along -z onto `scan` (the closest scan point to G where it misses).
/// Throws naming every iBUG point the rules need and the file lacks.
Conversion landmarks_from_ibug68(const Ibug68& ibug, const geometry::MeshQuery& scan,
                                 const std::string& source);

/// Fills the points `ibug` lacks (a 51-point file has no jaw line) from `reference`, a
/// complete 68-point layout of another face: a similarity transform (Umeyama) fitted on the
/// points both have carries the reference's points over, and each lands on the closest
/// point of `scan`. Returns the iBUG numbers filled. Throws when fewer than 6 points are shared.
std::vector<int> fill_missing_ibug68(Ibug68& ibug, const Ibug68& reference,
                                     const geometry::MeshQuery& scan, const std::string& source);

}  // namespace facerig::landmarks
