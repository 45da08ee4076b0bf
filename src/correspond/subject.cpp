#include "correspond/subject.h"

#include <chrono>

#include "geometry/mesh_query.h"

namespace facerig::correspond {

std::vector<CaptureResult> correspond_subject(const io::Subject& s, const CorrespondOptions& options,
                                              bool trust_landmarks, const std::function<void(int, int)>& progress) {
  using Clock = std::chrono::steady_clock;
  std::vector<CaptureResult> out;
  landmarks::Landmarks neutral_landmarks;
  for (const auto& e : s.captures) {
    CaptureResult c;
    c.name = e.name;
    const auto t = Clock::now();
    io::Capture cap = io::load_capture(s, e, /*all_textures=*/true);
    c.read_ms = std::chrono::duration<double, std::milli>(Clock::now() - t).count();
    const geometry::MeshQuery& q = *cap.surface;  // built by load_capture
    if (e.name == "neutral")
      neutral_landmarks = cap.landmarks;
    else if (!trust_landmarks)
      c.repair = repair_edge_landmarks(neutral_landmarks, cap.landmarks, cap.mesh, q);
    c.result = correspond(cap.mesh, q, cap.landmarks, options, e.mesh.string());
    out.push_back(std::move(c));
    if (progress) progress(int(out.size()), int(s.captures.size()));
  }
  return out;
}

}  // namespace facerig::correspond
