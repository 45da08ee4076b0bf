// facerig landmarks from-ibug68 | check | detect.
#include "app/verbs.h"

#include <cmath>
#include <cstdio>
#include <future>
#include <nlohmann/json.hpp>

#include "app/detected.h"
#include "app/inputs.h"
#include "app/output.h"
#include "core/error.h"
#include "geometry/mesh_query.h"
#include "io/mesh_io.h"
#include "landmarks/facerig48.h"
#include "landmarks/ibug68.h"
#include "reconstruct/detect.h"
#include "reconstruct/detect_texture.h"
#include "reconstruct/detect_verdict.h"

namespace facerig::app {
namespace fs = std::filesystem;

int run_landmarks_from_ibug68(const FromIbugArgs& a) {
  const Mesh mesh = io::read_mesh(a.mesh);
  landmarks::Ibug68 ibug = landmarks::read_ibug68(a.ibug);
  const geometry::MeshQuery scan(mesh.V, mesh.F);
  std::vector<int> filled;
  if (!a.fill_from.empty())
    filled = landmarks::fill_missing_ibug68(ibug, landmarks::read_ibug68(a.fill_from), scan, a.ibug.string());
  const auto conv = landmarks::landmarks_from_ibug68(ibug, scan, a.ibug.string());
  // A result far off the mesh means the points and the mesh do not belong together.
  landmarks::check_on_surface(conv.landmarks, scan, a.ibug.string() + " on " + a.mesh.string());
  nlohmann::json how = nlohmann::json::object();
  for (int i = 0; i < landmarks::kCount; ++i)
    how[std::string(landmarks::names()[i])] =
        conv.how[i] == landmarks::Construction::given ? "ibug"
        : conv.how[i] == landmarks::Construction::ray ? "ray" : "closest";
  landmarks::write_landmarks(a.out, conv.landmarks,
                             {{"source", {{"mesh", a.mesh.string()}, {"ibug68", a.ibug.string()}}},
                              {"constructed_how", how},
                              {"ibug_filled_from_reference", filled},
                              {"reference", a.fill_from.string()}});
  print_written({a.out});
  return 0;
}

int run_landmarks_check(const CheckLandmarksArgs& a) {
  const auto l = landmarks::read_landmarks(a.landmarks);
  const double h = landmarks::face_size(l);
  std::printf("%s: 48 landmarks, face size h = %.4g\n", a.landmarks.string().c_str(), h);
  if (!a.mesh.empty()) {
    const Mesh mesh = io::read_mesh(a.mesh, {.load_texture = false});
    const geometry::MeshQuery q(mesh.V, mesh.F);
    landmarks::check_on_surface(l, q, a.landmarks.string() + " on " + a.mesh.string());
    double worst = 0;
    int worst_i = 0;
    for (int i = 0; i < landmarks::kCount; ++i) {
      const auto c = q.closest_point(l.P.row(i).transpose());
      if (c && c->distance > worst) worst = c->distance, worst_i = i;
    }
    std::printf("all within 0.05 h of %s; farthest: %s at %.4g (%.3f h)\n", a.mesh.string().c_str(),
                std::string(landmarks::names()[worst_i]).c_str(), worst, worst / h);
  }
  return 0;
}

int run_landmarks_detect(const DetectLandmarksArgs& a) {
  check_units_option(a.units, "landmarks detect", /*allow_auto=*/true);
  // The model is read while the scan is read and its ray-casting structure built: an imported
  // ICT-FaceKit model (100 modes and 57 expressions, 13 MB) takes about 0.16 s to read
  // (`facerig info` on it: 0.19 s, 0.03 s of which is starting the binary), a 75k-vertex scan
  // and its BVH 0.1-0.15 s.
  auto model_read = std::async(std::launch::async, [&] { return read_template_model(a.model); });
  Mesh scan = io::read_mesh(a.scan, {.load_texture = a.use_texture});
  if (a.use_texture && (scan.texture.empty() || !scan.has_uv()))
    throw file_error(a.scan, "has no registered texture (texture coordinates and an image) for --use-texture");
  if (a.units == "auto")
    scan.units = a.units;  // auto overrides: a GLB says metres whatever it holds
  else
    apply_units(scan, a.units);
  const geometry::MeshQuery q(scan.V, scan.F);
  const reconstruct::FaceModel model = model_read.get();
  reconstruct::DetectOptions o;
  o.max_modes = a.max_modes;
  o.open_jaw = a.open_jaw;
  if (scan.units == "auto") {
    o.estimate_scale = true;
    scan.units.clear();
  }
  reconstruct::DetectResult r = reconstruct::detect_landmarks(scan, q, model, o, a.scan.string());
  nlohmann::ordered_json texture_report;
  if (a.use_texture) {
    const auto t = reconstruct::refine_with_texture(r.landmarks, scan, q, r.face_axes, 0.015 * r.face_size);
    r.landmarks = t.landmarks;
    texture_report["refined"] = t.refined;
    for (int k = 0; k < landmarks::kCount; ++k)
      if (t.moved[std::size_t(k)] > 0) texture_report["moved"][std::string(landmarks::names()[std::size_t(k)])] = t.moved[std::size_t(k)];
    std::printf("texture: %d of the 8 lip and eyelid points moved\n", t.refined);
  }
  const int low_i = confidences(r).first;
  const reconstruct::DetectVerdict verdict = reconstruct::judge_detection(r);
  write_detected(a.out, r, a.model, a.scan);
  std::printf("detected 48 landmarks in %.0f ms: fit %.3g RMS (scan units), scale %.3f, turned %.1f deg; least sure: %s (%.2f)\n",
              r.ms, r.fit_rms, r.pose.scale, r.pose.rotation_degrees(), std::string(landmarks::names()[std::size_t(low_i)]).c_str(),
              r.confidence[std::size_t(low_i)]);
  Written written{{a.out}};
  if (!a.report.empty()) {
    nlohmann::ordered_json j;
    j["scan"] = a.scan.string();
    j["model"] = a.model.string();
    j["fit_rms"] = r.fit_rms;
    j["ms"] = r.ms;
    j["ms_steps"] = {{"scan_edges", r.ms_phase[0]},
                     {"coarse_search", r.ms_phase[1] - r.ms_phase[0]},
                     {"candidates", r.ms_phase[2] - r.ms_phase[1]},
                     {"final_fit", r.ms_phase[3] - r.ms_phase[2]},
                     {"points", r.ms - r.ms_phase[3]}};
    j["start"] = r.start;
    j["open_jaw"] = {{"expression", r.jaw_expression}, {"won", r.started_open}};
    j["pose"] = {{"scale", r.pose.scale}, {"rotation_degrees", r.pose.rotation_degrees()}, {"t", {r.pose.t.x(), r.pose.t.y(), r.pose.t.z()}}};
    j["coefficients"] = std::vector<double>(r.coefficients.data(), r.coefficients.data() + r.coefficients.size());
    for (int k = 0; k < landmarks::kCount; ++k)
      j["points"][std::string(landmarks::names()[std::size_t(k)])] = {
          {"confidence", r.confidence[std::size_t(k)]}, {"local_rms", r.local_rms[std::size_t(k)]},
          {"found", reconstruct::found_name(r.found[std::size_t(k)])}};
    if (a.use_texture) j["texture"] = texture_report;
    j["face_size"] = r.face_size;
    j["verdict"] = verdict_json(verdict);
    // The fitted model's iBUG-68 points on the scan, keyed by iBUG number (scan units).
    for (int i = 0; i < 68; ++i)
      if (r.ibug68.row(i).allFinite()) j["ibug68"][std::to_string(i + 1)] = {r.ibug68(i, 0), r.ibug68(i, 1), r.ibug68(i, 2)};
    written.report(a.report, j);
  }
  const int status = written.print();
  if (!verdict.sure) throw UnsureError(unsure_message(verdict, a.out));
  return status;
}


}  // namespace facerig::app
