#include "reconstruct/detect_verdict.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "landmarks/facerig48.h"

namespace facerig::reconstruct {

DetectVerdict judge_detection(const DetectResult& r, const VerdictLimits& limits) {
  DetectVerdict v;
  const double h = r.face_size;
  char text[256];
  // 1. How closely the model lies on the scan.
  const double limit = std::max(limits.rms_over_h * h, limits.rms_over_roughness * r.scan_roughness);
  if (h > 0 && r.fit_rms > limit) {
    std::snprintf(text, sizeof text,
                  "the model lies %.3g from the scan on average, %.4f of the face's size; a right fit on this scan leaves under %.3g",
                  r.fit_rms, r.fit_rms / h, limit);
    v.reasons.push_back(text);
  }
  // 2. The size, where the units say what it should be.
  if (r.units_scale > 0) {
    const double ratio = r.pose.scale / r.units_scale;
    if (std::abs(std::log(ratio)) > std::log1p(limits.scale_off)) {
      std::snprintf(text, sizeof text, "the face came out %.0f %% %s than a face in the scan's units", std::abs(ratio - 1) * 100,
                    ratio > 1 ? "larger" : "smaller");
      v.reasons.push_back(text);
    }
  }
  v.sure = v.reasons.empty();
  // The points to look at: where the model misfits locally, worst first; when the whole fit is
  // in doubt, every point, worst first.
  std::vector<int> order(landmarks::kCount);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return r.local_rms[std::size_t(a)] > r.local_rms[std::size_t(b)]; });
  for (int k : order)
    if (!v.sure || r.local_rms[std::size_t(k)] > limits.point_rms_over_h * h) v.check.push_back(k);
  return v;
}

std::string check_list(const DetectVerdict& v) {
  if (int(v.check.size()) == landmarks::kCount) {
    std::string worst;
    for (std::size_t i = 0; i < 3; ++i) worst += (i ? ", " : "") + std::string(landmarks::names()[std::size_t(v.check[i])]);
    return "every point (worst " + worst + ")";
  }
  std::string out;
  for (std::size_t i = 0; i < v.check.size(); ++i) out += (i ? ", " : "") + std::string(landmarks::names()[std::size_t(v.check[i])]);
  return out;
}

}  // namespace facerig::reconstruct
