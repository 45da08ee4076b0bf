#include "reconstruct/detect_texture.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

namespace facerig::reconstruct {

namespace {

// Bilinear colour (0..1 RGB) of the texture at (u, v) (OBJ convention: v up).
Eigen::Vector3d colour_at(const Image& im, const Eigen::Vector2d& uv) {
  const double x = std::clamp(uv.x(), 0.0, 1.0) * (im.width - 1), y = (1 - std::clamp(uv.y(), 0.0, 1.0)) * (im.height - 1);
  const int x0 = int(x), y0 = int(y), x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const double fx = x - x0, fy = y - y0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    const int kk = im.channels >= 3 ? k : 0;  // grey (and grey + alpha): channel 0 for all three
    auto at = [&](int xx, int yy) { return double(im.at(xx, yy)[kk]); };
    c[k] = ((1 - fx) * (1 - fy) * at(x0, y0) + fx * (1 - fy) * at(x1, y0) + (1 - fx) * fy * at(x0, y1) + fx * fy * at(x1, y1)) / 255.0;
  }
  return c;
}

struct Profile {
  std::vector<double> s, value;
  std::vector<Eigen::Vector3d> point;
};

// The feature along p + s dir (s in [-reach, reach]), each sample put on the scan.
template <class Feature>
Profile profile(const Mesh& scan, const geometry::MeshQuery& surface, const Eigen::Vector3d& p, const Eigen::Vector3d& dir,
                double reach, Feature feature) {
  Profile pr;
  const int n = 33;
  for (int i = 0; i < n; ++i) {
    const double s = -reach + 2 * reach * i / (n - 1);
    const auto sp = surface.closest_point(p + s * dir, 0.5 * reach);
    if (!sp) continue;
    Eigen::Vector2d uv = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) {
      const int t = scan.FTC.rows() ? scan.FTC(sp->face, k) : scan.F(sp->face, k);
      uv += sp->bary[k] * scan.TC.row(t).transpose();
    }
    pr.s.push_back(s);
    pr.value.push_back(feature(colour_at(scan.texture, uv)));
    pr.point.push_back(sp->point);
  }
  return pr;
}

// Where along the profile the score (per sample, from the smoothed profile) is best, with the
// prior; nullopt when the best does not stand out of the profile's own spread.
template <class Score>
std::optional<std::size_t> best_along(const Profile& pr, double reach, Score score) {
  const std::size_t n = pr.value.size();
  if (n < 9) return std::nullopt;
  std::vector<double> sm(n);
  for (std::size_t i = 0; i < n; ++i) {
    double a = 0, w = 0;
    for (std::size_t j = i > 1 ? i - 2 : 0; j < std::min(n, i + 3); ++j) a += pr.value[j], ++w;
    sm[i] = a / w;
  }
  std::vector<double> sc(n, -1e300);
  for (std::size_t i = 1; i + 1 < n; ++i) sc[i] = score(sm, i);
  std::vector<double> finite;
  for (double x : sc)
    if (x > -1e299) finite.push_back(x);
  std::sort(finite.begin(), finite.end());
  const double med = finite[finite.size() / 2], spread = finite.back() - finite.front();
  if (spread < 0.02) return std::nullopt;  // a flat profile: no edge in the texture here
  const double sigma = reach;  // the prior: -(s / sigma)^2 / 2 against edge strengths in 0..1
  std::size_t best = 0;
  double best_v = -1e300;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double v = (sc[i] - med) / spread - 0.5 * std::pow(pr.s[i] / sigma, 2);
    if (v > best_v) best_v = v, best = i;
  }
  if ((sc[best] - med) / spread < 0.35) return std::nullopt;
  return best;
}

}  // namespace

TextureRefinement refine_with_texture(const landmarks::Landmarks& detected, const Mesh& scan,
                                      const geometry::MeshQuery& surface, const Eigen::Matrix3d& axes, double reach) {
  TextureRefinement out;
  out.landmarks = detected;
  if (scan.texture.empty() || !scan.has_uv()) return out;
  const Eigen::Vector3d up = axes.col(1);
  // Redness: lips are redder than the skin around them, whatever the skin's tone.
  auto redness = [](const Eigen::Vector3d& c) { return (c[0] - c[1]) / std::max(0.05, c.sum()); };
  auto darkness = [](const Eigen::Vector3d& c) { return 1 - c.mean(); };
  struct Job {
    const char* name;
    bool lip;
    double sign;  // lips: the sign of d(redness)/d(up) at the border
  };
  const Job jobs[] = {{"lip_upper_outer_r", true, -1}, {"lip_upper_outer_l", true, -1}, {"lip_lower_outer_l", true, +1},
                      {"lip_lower_outer_r", true, +1}, {"eye_upper_r", false, 0},       {"eye_lower_r", false, 0},
                      {"eye_upper_l", false, 0},       {"eye_lower_l", false, 0}};
  for (const Job& j : jobs) {
    const int k = landmarks::index_of(j.name);
    const Eigen::Vector3d p = detected.P.row(k).transpose();
    std::optional<std::size_t> at;
    Profile pr;
    if (j.lip) {
      pr = profile(scan, surface, p, up, reach, redness);
      at = best_along(pr, reach, [&](const std::vector<double>& v, std::size_t i) {
        return j.sign * (v[i + 1] - v[i - 1]) / std::max(1e-9, pr.s[i + 1] - pr.s[i - 1]) * reach;
      });
    } else {
      pr = profile(scan, surface, p, up, reach, darkness);
      at = best_along(pr, reach, [&](const std::vector<double>& v, std::size_t i) { return v[i]; });
    }
    if (!at) continue;
    const Eigen::Vector3d q = pr.point[*at];
    out.moved[std::size_t(k)] = (q - p).norm();
    out.landmarks.P.row(k) = q.transpose();
    ++out.refined;
  }
  return out;
}

}  // namespace facerig::reconstruct
