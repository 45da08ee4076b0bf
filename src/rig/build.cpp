#include "rig/build.h"

#include <algorithm>
#include <chrono>

#include "align/head_motion.h"
#include "align/rigid.h"
#include "correspond/registered.h"
#include "geometry/mesh_query.h"
#include "io/mesh_io.h"
#include <optional>
#include <spdlog/spdlog.h>
#include "core/error.h"

namespace facerig::rig {

namespace {
io::ReadOptions read_options(const io::CaptureEntry& e) {
  io::ReadOptions ro;
  ro.gltf_mesh = e.gltf_mesh;
  ro.morph_target = e.morph_target;
  ro.load_texture = false;
  return ro;
}

// A registered set: every capture is the neutral's mesh with moved vertices (one topology,
// landmarks as vertex ids), as modelling tools and registered captures give. Then only the
// neutral needs correspondence: each template vertex keeps its triangle and barycentrics on
// the neutral, and takes the same point of every other capture, with no drift at all.
// Returns the captures "in correspondence", or nothing when the set is not registered.
std::optional<std::vector<correspond::CaptureResult>> registered_captures(const io::Subject& s, const BuildOptions& o,
                                                                          const std::function<void(int, int)>& progress) {
  if (s.captures.size() < 2 || s.captures.front().name != "neutral") return std::nullopt;
  for (const auto& e : s.captures)
    if (e.landmark_vertices.is_null()) {
      spdlog::debug("{}: {} has a landmark file: separate scans", s.name, e.name);
      return std::nullopt;  // landmarks given per scan: separate scans
    }
  const Mesh first_other = io::read_mesh(s.captures[1].mesh, read_options(s.captures[1]));
  const io::Capture neutral = io::load_capture(s, s.captures.front());
  // Vertex ids, not triangles, carry the registration: a quad file's triangulation can differ
  // from shape to shape (tinyobjloader splits each quad by its shape).
  if (first_other.V.rows() != neutral.mesh.V.rows() || first_other.F.rows() != neutral.mesh.F.rows()) {
    spdlog::debug("{}: not a registered set ({} and {} vertices)", s.name, neutral.mesh.V.rows(), first_other.V.rows());
    return std::nullopt;
  }
  std::vector<correspond::CaptureResult> out;
  correspond::CaptureResult n;
  n.name = "neutral";
  n.result = correspond::correspond(neutral.mesh, *neutral.surface, neutral.landmarks,
                                    correspond::projection_options(o.correspond, o.trust_landmarks),
                                    s.captures.front().mesh.string());
  out.reserve(s.captures.size());  // P0 below refers into out: no reallocation after this
  out.push_back(std::move(n));
  const Eigen::MatrixXd& P0 = out.front().result.mesh.V;
  const std::vector<geometry::SurfacePoint> at = correspond::locate_on(*neutral.surface, P0);
  if (progress) progress(1, int(s.captures.size()));
  for (std::size_t k = 1; k < s.captures.size(); ++k) {
    const auto& e = s.captures[k];
    const Mesh m = k == 1 ? first_other : io::read_mesh(e.mesh, read_options(e));
    if (m.V.rows() != neutral.mesh.V.rows())
      throw Error(e.mesh.string() + " (" + e.name + "): not the neutral's topology, while the first expression is: "
                  "a registered set must share one topology throughout");
    correspond::CaptureResult c;
    c.name = e.name;
    c.result.mesh = out.front().result.mesh;
    c.result.steps = out.front().result.steps;
    c.result.mesh.V = correspond::carry_points(at, neutral.mesh.F, m.V);
    out.push_back(std::move(c));
    if (progress) progress(int(k + 1), int(s.captures.size()));
  }
  return out;
}
}  // namespace

nlohmann::ordered_json head_motion_report(const align::HeadMotion& m) {
  const Eigen::Matrix3d& R = m.T.R;
  return {{"rotation_deg", m.T.rotation_degrees()},
          {"translation", {m.T.t[0], m.T.t[1], m.T.t[2]}},
          {"rotation", {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}}},
          {"stable_region_rms", m.face_rms},
          {"skull_points", m.skull_points},
          {"skull_rms", m.skull_rms},
          {"iterations", m.iterations},
          {"ms", m.ms}};
}

BuildResult build_rig(const io::Subject& s, const BuildOptions& o, const std::function<void(int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  auto registered = registered_captures(s, o, progress);
  const auto captures = registered ? std::move(*registered)
                                   : correspond::correspond_subject(s, o.correspond, o.trust_landmarks, progress,
                                                                    /*all_textures=*/false);
  BuildResult b = rig_from_correspondence(s, captures, o);
  b.report["registered"] = registered.has_value();
  b.report["ms"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return b;
}

BuildResult rig_from_correspondence(const io::Subject& s, const std::vector<correspond::CaptureResult>& captures,
                                    const BuildOptions& o) {
  if (captures.empty() || captures.front().name != "neutral")
    throw Error(s.name + ": a rig needs the neutral corresponded first");
  const auto t0 = std::chrono::steady_clock::now();
  BuildResult b;
  const auto& neutral = captures.front();
  b.rig.neutral = neutral.result.mesh;
  b.rig.neutral.units = s.units;
  const Eigen::MatrixXd& P0 = b.rig.neutral.V;
  const align::HeadReference face_alone = align::face_reference(P0);  // captures without a head motion of their own
  b.report["subject"] = s.name;
  b.report["units"] = s.units;
  nlohmann::json sources = nlohmann::json::object();
  for (const auto& c : captures) {
    nlohmann::ordered_json j;
    const auto& last = c.result.steps.back();
    j["correspondence"] = {{"missed", last.missed}, {"flipped", last.flipped}, {"fallback", last.fallback},
                           {"residual_mean", c.result.residual.mean}, {"ms", c.result.total_ms}};
    j["read_ms"] = c.read_ms;
    sources[c.name] = s.find(c.name)->mesh.string();
    if (c.name == "neutral") {
      b.report["captures"][c.name] = j;
      continue;
    }
    // T maps the neutral onto the expression; its inverse brings the expression home. Where the
    // correspondence estimated it with the skull's skin (align/head_motion.h) that estimate is
    // used; otherwise the face's stable region, robustly.
    const align::HeadMotion fit = c.head ? *c.head : align::stable_region_motion(face_alone, c.result.mesh.V);
    b.motion[c.name] = fit.T;
    const align::RigidTransform home = fit.T.inverse();
    const Eigen::MatrixXd D = home.apply(c.result.mesh.V) - P0;
    b.rig.shapes.push_back({c.name, D});
    const Eigen::VectorXd len = D.rowwise().norm();
    j["motion_removed"] = head_motion_report(fit);
    j["displacement"] = {{"mean", len.mean()}, {"max", len.maxCoeff()}};
    b.report["captures"][c.name] = j;
  }
  // Both eyes closed is the sum of separate blinks where a source has them (conventions.md).
  if (!b.rig.find("eyes_closed")) {
    const MorphTarget* l = b.rig.find("eyeBlinkLeft") ? b.rig.find("eyeBlinkLeft") : b.rig.find("eyeBlink_L");
    const MorphTarget* r = b.rig.find("eyeBlinkRight") ? b.rig.find("eyeBlinkRight") : b.rig.find("eyeBlink_R");
    if (l && r) b.rig.shapes.push_back({"eyes_closed", l->D + r->D});
  }
  b.rig.metadata = {{"convention", "facerig-48"}, {"template", "facerig48-template v1"},
                    {"steps", o.correspond.steps}, {"subject", s.name}, {"units", s.units}, {"sources", sources}};
  b.report["ms"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return b;
}

}  // namespace facerig::rig
