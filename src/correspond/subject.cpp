#include "correspond/subject.h"

#include <tbb/parallel_for.h>

#include <chrono>
#include <exception>
#include <mutex>

#include "core/error.h"
#include "geometry/mesh_query.h"

namespace facerig::correspond {

namespace {
CaptureResult correspond_capture(const io::Subject& s, const io::CaptureEntry& e, const CorrespondOptions& options,
                                 const landmarks::Landmarks* neutral_landmarks, bool all_textures,
                                 landmarks::Landmarks* landmarks_out, io::Capture* capture_out = nullptr,
                                 const align::HeadReference* head = nullptr) {
  using Clock = std::chrono::steady_clock;
  CaptureResult c;
  c.name = e.name;
  const auto t = Clock::now();
  io::Capture cap = io::load_capture(s, e, all_textures);
  c.read_ms = std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  const geometry::MeshQuery& q = *cap.surface;  // built by load_capture
  if (neutral_landmarks) c.repair = repair_edge_landmarks(*neutral_landmarks, cap.landmarks, q);
  c.result = correspond(cap.mesh, q, cap.landmarks, options, e.mesh.string());
  if (head) c.head = align::head_motion(*head, c.result.mesh.V, q);
  if (landmarks_out) *landmarks_out = cap.landmarks;
  if (capture_out) *capture_out = std::move(cap);
  return c;
}

CaptureResult track_capture(const io::Subject& s, const io::CaptureEntry& e, const TrackPrecomputation& pre,
                            const TrackOptions& options, bool all_textures, const align::HeadReference* head) {
  using Clock = std::chrono::steady_clock;
  CaptureResult c;
  c.name = e.name;
  c.tracked = true;
  const auto t = Clock::now();
  io::Capture cap = io::load_capture(s, e, all_textures);
  c.read_ms = std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  c.result = track(pre, cap.mesh, *cap.surface, cap.landmarks, options, e.mesh.string(), &c.track);
  if (head) c.head = align::head_motion(*head, c.result.mesh.V, *cap.surface);
  return c;
}
}  // namespace

CorrespondOptions projection_options(const CorrespondOptions& options, bool trust_landmarks) {
  CorrespondOptions o = options;
  if (trust_landmarks) o.lip_seam = false;
  return o;
}

std::vector<CaptureResult> correspond_subject(const io::Subject& s, const CorrespondOptions& options,
                                              bool trust_landmarks, const std::function<void(int, int)>& progress,
                                              bool all_textures) {
  if (options.method != "track" && options.method != "project")
    throw Error("correspondence method \"" + options.method + "\": use track (the neutral followed onto each "
                "expression) or project (each scan on its own, as the paper)");
  const int total = int(s.captures.size());
  std::vector<CaptureResult> out(s.captures.size());
  std::mutex report;
  int done = 0;
  auto finished = [&] {
    const std::lock_guard lock(report);
    if (progress) progress(++done, total);
  };
  const CorrespondOptions projection = projection_options(options, trust_landmarks);
  // The neutral first: expressions start from it (track) or predict their edge landmarks from it.
  landmarks::Landmarks neutral_landmarks;
  std::size_t first = 0;
  const bool has_neutral = !s.captures.empty() && s.captures.front().name == "neutral";
  io::Capture neutral_capture;
  if (has_neutral) {
    out[0] = correspond_capture(s, s.captures[0], projection, nullptr, all_textures, &neutral_landmarks, &neutral_capture);
    finished();
    first = 1;
  }
  const bool tracking = options.method == "track" && has_neutral;
  TrackOptions track_options;
  if (trust_landmarks) track_options.edge_clearance = 0;  // every landmark at full weight, as given
  track_options.lip_seam = projection.lip_seam;            // the same lips in every capture
  if (tracking) {
    // The neutral over holes and shadows: what its scan does not see continued smoothly from
    // what it does (no fin where the projection collapsed onto the scan's edge), before every
    // expression starts from it.
    auto& r = out[0].result;
    const geometry::MeshQuery& q = *neutral_capture.surface;
    const double h = landmarks::face_size(neutral_capture.landmarks);
    const std::vector<bool> seen = seen_by_scan(r.mesh.V, q, 1e-4 * h);
    out[0].track.unseen = fill_unseen(r.mesh.V, r.mesh.F, seen);
    if (r.mesh.has_per_vertex_uv()) fill_unseen(r.mesh.TC, r.mesh.F, seen);  // the colour camera saw most shadows
    std::vector<double> dist(static_cast<std::size_t>(r.mesh.V.rows()), 0.0);
    for (Eigen::Index i = 0; i < r.mesh.V.rows(); ++i)
      if (!seen[std::size_t(i)])
        if (const auto c = q.closest_point(r.mesh.V.row(i).transpose())) dist[std::size_t(i)] = c->distance;
    r.residual = summarize(std::move(dist));
  }
  const TrackPrecomputation pre =
      tracking ? track_precomputation(out[0].result.mesh.V, out[0].result.mesh.F, options.steps,
                                      track_options.node_steps_back, track_options.cotangent)
               : TrackPrecomputation{};
  // The head's motion comes from the skin over the skull too, where the neutral's scan shows it.
  std::optional<align::HeadReference> head;
  if (has_neutral) {
    head = align::head_reference(out[0].result.mesh.V, neutral_capture.mesh);
    if (head->skull.rows() == 0) head.reset();
  }
  // Then the expressions, independent of each other, as parallel tasks (each builds its own
  // BVH; TBB shares the cores with the loops inside). Errors surface in capture order, as a
  // serial loop's would.
  std::vector<std::exception_ptr> errors(s.captures.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(first, s.captures.size(), 1), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      try {
        if (tracking) {
          out[i] = track_capture(s, s.captures[i], pre, track_options, all_textures, head ? &*head : nullptr);
        } else {
          const bool repair = !trust_landmarks && s.captures[i].name != "neutral" && first == 1;
          out[i] = correspond_capture(s, s.captures[i], projection, repair ? &neutral_landmarks : nullptr, all_textures,
                                      nullptr, nullptr, head ? &*head : nullptr);
        }
        finished();
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  });
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return out;
}

}  // namespace facerig::correspond
