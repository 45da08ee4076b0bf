#include "correspond/subject.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>

#include "geometry/mesh_query.h"

namespace facerig::correspond {

namespace {
CaptureResult correspond_capture(const io::Subject& s, const io::CaptureEntry& e, const CorrespondOptions& options,
                                 const landmarks::Landmarks* neutral_landmarks, bool all_textures,
                                 landmarks::Landmarks* landmarks_out) {
  using Clock = std::chrono::steady_clock;
  CaptureResult c;
  c.name = e.name;
  const auto t = Clock::now();
  io::Capture cap = io::load_capture(s, e, all_textures);
  c.read_ms = std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  const geometry::MeshQuery& q = *cap.surface;  // built by load_capture
  if (neutral_landmarks) c.repair = repair_edge_landmarks(*neutral_landmarks, cap.landmarks, cap.mesh, q);
  c.result = correspond(cap.mesh, q, cap.landmarks, options, e.mesh.string());
  if (landmarks_out) *landmarks_out = cap.landmarks;
  return c;
}
}  // namespace

std::vector<CaptureResult> correspond_subject(const io::Subject& s, const CorrespondOptions& options,
                                              bool trust_landmarks, const std::function<void(int, int)>& progress,
                                              bool all_textures) {
  const int total = int(s.captures.size());
  std::vector<CaptureResult> out(s.captures.size());
  std::mutex report;
  int done = 0;
  auto finished = [&] {
    const std::lock_guard lock(report);
    if (progress) progress(++done, total);
  };
  // The neutral first: expressions predict their edge landmarks from it.
  landmarks::Landmarks neutral_landmarks;
  std::size_t first = 0;
  if (!s.captures.empty() && s.captures.front().name == "neutral") {
    out[0] = correspond_capture(s, s.captures[0], options, nullptr, all_textures, &neutral_landmarks);
    finished();
    first = 1;
  }
  // Then the expressions, independent of each other, on the machine's cores (one capture per
  // task; each builds its own BVH). Errors surface in capture order, as a serial loop's would.
  std::vector<std::exception_ptr> errors(s.captures.size());
  std::atomic<std::size_t> next{first};
  auto work = [&] {
    for (std::size_t i; (i = next++) < s.captures.size();) {
      try {
        const bool repair = !trust_landmarks && s.captures[i].name != "neutral" && first == 1;
        out[i] = correspond_capture(s, s.captures[i], options, repair ? &neutral_landmarks : nullptr, all_textures,
                                    nullptr);
        finished();
      } catch (...) {
        errors[i] = std::current_exception();
        next = s.captures.size();  // stop handing out work
      }
    }
  };
  const std::size_t threads =
      std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, std::max<std::size_t>(1, s.captures.size() - first));
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return out;
}

}  // namespace facerig::correspond
