#include "app/correspond_run.h"

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <chrono>

#include "app/progress.h"
#include "rig/build.h"
#include "io/mesh_io.h"
#include "landmarks/facerig48.h"

namespace facerig::app {
namespace fs = std::filesystem;

nlohmann::ordered_json correspond_report(const correspond::CorrespondResult& r) {
  nlohmann::ordered_json j;
  j["vertices"] = r.mesh.V.rows();
  j["triangles"] = r.mesh.F.rows();
  j["units"] = r.mesh.units;
  nlohmann::ordered_json steps = nlohmann::ordered_json::array();
  for (const auto& s : r.steps)
    steps.push_back({{"kind", std::string(1, s.kind)}, {"vertices", s.vertices}, {"triangles", s.triangles},
                     {"projected", s.projected}, {"fallback_closest", s.fallback}, {"missed", s.missed},
                     {"wrong_sheet_hits", s.wrong_sheet}, {"flipped", s.flipped},
                     {"flipped_before_repair", s.flipped_before_repair},
                     {"subdivide_ms", s.subdivide_ms}, {"project_ms", s.project_ms}});
  j["steps"] = steps;
  j["residual_to_scan"] = {{"mean", r.residual.mean}, {"p95", r.residual.p95}, {"max", r.residual.max}};
  j["landmark_residual_max"] = r.landmark_residual_max;
  // Closed lips: the inner-lip points moved into the crease between the lips (lip_seam.h).
  nlohmann::ordered_json seam = nlohmann::ordered_json::array();
  for (int k : r.lips_into_seam) seam.push_back(std::string(landmarks::names()[std::size_t(k)]));
  j["lips_into_seam"] = seam;
  j["time_ms"] = {{"bvh", r.bvh_ms}, {"residual", r.residual_ms}, {"correspond_total", r.total_ms}};
  j["warnings"] = r.warnings;
  return j;
}

SubjectRun correspond_subject(const io::Subject& s, const std::string& steps, const fs::path& out,
                              const std::string& format, bool trust_landmarks, bool quiet, const std::string& method) {
  SubjectRun run;
  run.report["subject"] = s.name;
  run.report["steps"] = steps;
  run.report["method"] = method;
  run.report["landmarks"] = trust_landmarks      ? "pinned as given"
                            : method == "track" ? "soft, contour points fading out near a scan's border"
                                                : "contour points on a scan edge predicted from the neutral";
  Progress progress("correspond", int(s.captures.size()), quiet);
  correspond::CorrespondOptions opt;
  opt.steps = steps;
  opt.method = method;
  auto results = correspond::correspond_subject(s, opt, trust_landmarks,
                                                progress.callback());
  // The captures' files written side by side (each on its own, atomically; a serial loop was
  // 180 ms of one core at the end of a 7-capture subject), then reported in capture order.
  std::vector<std::vector<fs::path>> written_by(results.size());
  std::vector<double> write_ms_by(results.size());
  tbb::parallel_for(std::size_t(0), results.size(), [&](std::size_t i) {
    const auto t = std::chrono::steady_clock::now();
    written_by[i] = io::write_mesh(out / (results[i].name + "." + format), results[i].result.mesh);
    write_ms_by[i] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  });
  for (std::size_t i = 0; i < results.size(); ++i) {
    auto& c = results[i];
    for (const auto& w : c.result.warnings) spdlog::warn("{}", w);
    const auto& written = written_by[i];
    const double write_ms = write_ms_by[i];
    auto j = correspond_report(c.result);
    j["scan"] = s.find(c.name)->mesh.string();
    nlohmann::ordered_json repaired = nlohmann::ordered_json::object();
    for (std::size_t k = 0; k < c.repair.replaced.size(); ++k)
      repaired[std::string(landmarks::names()[c.repair.replaced[k]])] = c.repair.moved_by[k];
    // Vertices the scan does not see (holes, shadows, beyond its edge): on the smooth continuation
    // of the rest (track; the neutral's filled by a thin plate) or on the subdivided surface (project).
    j["unseen"] = method == "track" ? c.track.unseen : c.result.steps.back().missed;
    if (c.tracked) {
      j["tracked_from_neutral"] = {{"matched", c.track.matched}, {"snapped", c.track.snapped},
                                   {"unseen", c.track.unseen}, {"flipped", c.track.flipped},
                                   {"data_rms", c.track.data_rms},
                                   {"ms", {{"match", c.track.match_ms}, {"solve", c.track.solve_ms}}},
                                   {"head_rotation_deg", c.track.motion.rotation_degrees()},
                                   {"landmark_weight", c.track.landmark_weight}};
    } else {
      j["landmarks_repaired_from_neutral"] = repaired;
    }
    // The head's motion from the neutral, the skull's skin with the face (align/head_motion.h).
    if (c.head) j["head_motion"] = rig::head_motion_report(*c.head);
    j["time_ms"]["read"] = c.read_ms;
    j["time_ms"]["write"] = write_ms;
    run.report["captures"][c.name] = j;
    run.written.insert(run.written.end(), written.begin(), written.end());
    run.results.push_back(std::move(c));
  }
  return run;
}

}  // namespace facerig::app
