#include "app/verbs.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "align/rigid.h"
#include "app/progress.h"
#include "correspond/correspond.h"
#include "correspond/drift.h"
#include "correspond/landmark_repair.h"
#include "correspond/subject.h"
#include "core/error.h"
#include "core/files.h"
#include "core/text.h"
#include "geometry/mesh_query.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "io/subject.h"
#include "landmarks/facerig48.h"
#include "landmarks/ibug68.h"
#include "landmarks/pts.h"
#include "rig/animate.h"
#include "rig/average.h"
#include "rig/build.h"
#include "rig/rig.h"
#include "caricature/average.h"
#include "caricature/caricature.h"
#include "render/canvas.h"
#include "render/renderer.h"
#include "transfer/transfer.h"
#include "reconstruct/model.h"
#include "reconstruct/reconstruct.h"
#include "reconstruct/detect.h"
#include "reconstruct/detect_texture.h"
#include "speech/tts.h"
#include "speech/visemes.h"
#include "speech/builtin_visemes.h"
#include "render/sheet.h"
#include "render/video.h"
#include "sample/sample_face.h"

namespace facerig::app {
namespace fs = std::filesystem;

namespace {
void print_written(const std::vector<fs::path>& paths) {
  for (const auto& p : paths) std::printf("wrote %s\n", p.string().c_str());
}
}  // namespace

int run_sample(const SampleArgs& a) {
  Progress progress("sample", 7, a.quiet);
  sample::SampleOptions opt;
  opt.seed = a.seed;
  const auto written = sample::write_sample_subject(a.out, opt, progress.callback());
  print_written(written);
  return 0;
}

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

namespace {

reconstruct::FaceModel read_template_model(const fs::path& path) {
  reconstruct::FaceModel model = reconstruct::read_model(path);
  if (model.mean.V.rows() != 9648)
    throw file_error(path, "is not in template topology (" + std::to_string(model.mean.V.rows()) + " vertices, the template 9648)");
  return model;
}

// The least sure point and the confidences as a landmark file keeps them.
std::pair<int, nlohmann::json> confidences(const reconstruct::DetectResult& r) {
  int low_i = 0;
  nlohmann::json conf = nlohmann::json::object();
  for (int k = 0; k < landmarks::kCount; ++k) {
    if (r.confidence[std::size_t(k)] < r.confidence[std::size_t(low_i)]) low_i = k;
    conf[std::string(landmarks::names()[std::size_t(k)])] = std::round(r.confidence[std::size_t(k)] * 1000) / 1000;
  }
  return {low_i, conf};
}

void write_detected(const fs::path& out, const reconstruct::DetectResult& r, const fs::path& model, const fs::path& mesh) {
  landmarks::write_landmarks(out, r.landmarks, {{"detected_by", "facerig landmarks detect"}, {"model", model.filename().string()},
                                                {"mesh", mesh.filename().string()}, {"confidence", confidences(r).second}});
}

// Detection for build and transfer: one model for every scan; each set of points is written
// to out_dir/NAME.landmarks.json, with its confidences, to be looked at and mended.
struct SubjectDetector {
  reconstruct::FaceModel model;
  fs::path model_path, out_dir;
  std::mutex lock;
  nlohmann::json report = nlohmann::json::object();  // by capture name (sorted: tasks finish in any order)

  landmarks::Landmarks operator()(const std::string& name, const fs::path& mesh_file, const Mesh& scan,
                                  const geometry::MeshQuery& q, const std::string& source) {
    const reconstruct::DetectResult r = reconstruct::detect_landmarks(scan, q, model, {}, source);
    const fs::path out = out_dir / (name + ".landmarks.json");
    {
      const std::lock_guard<std::mutex> g(lock);
      fs::create_directories(out_dir);  // only once something is detected
    }
    write_detected(out, r, model_path, mesh_file);
    const int low_i = confidences(r).first;
    const std::lock_guard<std::mutex> g(lock);
    report[name] = {{"file", out.string()}, {"fit_rms", r.fit_rms}, {"ms", r.ms},
                    {"least_sure", landmarks::names()[std::size_t(low_i)]}, {"least_confidence", r.confidence[std::size_t(low_i)]}};
    return r.landmarks;
  }
};

}  // namespace

int run_landmarks_detect(const DetectLandmarksArgs& a) {
  if (!a.units.empty() && a.units != "auto") {
    try {
      metres_per_unit(a.units);
    } catch (const Error& e) {
      throw Error(std::string("landmarks detect --units: ") + e.what() + " or auto");
    }
  }
  Mesh scan = io::read_mesh(a.scan, {.load_texture = a.use_texture});
  if (a.use_texture && (scan.texture.empty() || !scan.has_uv()))
    throw file_error(a.scan, "has no registered texture (texture coordinates and an image) for --use-texture");
  if (scan.units.empty() || a.units == "auto") scan.units = a.units;  // auto overrides: a GLB says metres whatever it holds
  const reconstruct::FaceModel model = read_template_model(a.model);
  const geometry::MeshQuery q(scan.V, scan.F);
  reconstruct::DetectOptions o;
  o.max_modes = a.max_modes;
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
  write_detected(a.out, r, a.model, a.scan);
  std::printf("detected 48 landmarks in %.0f ms: fit %.3g RMS (scan units), scale %.3f, turned %.1f deg; least sure: %s (%.2f)\n",
              r.ms, r.fit_rms, r.pose.scale, r.pose.rotation_degrees(), std::string(landmarks::names()[std::size_t(low_i)]).c_str(),
              r.confidence[std::size_t(low_i)]);
  std::vector<fs::path> written{a.out};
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
    j["pose"] = {{"scale", r.pose.scale}, {"rotation_degrees", r.pose.rotation_degrees()}, {"t", {r.pose.t.x(), r.pose.t.y(), r.pose.t.z()}}};
    j["coefficients"] = std::vector<double>(r.coefficients.data(), r.coefficients.data() + r.coefficients.size());
    for (int k = 0; k < landmarks::kCount; ++k)
      j["points"][std::string(landmarks::names()[std::size_t(k)])] = {{"confidence", r.confidence[std::size_t(k)]}, {"local_rms", r.local_rms[std::size_t(k)]}};
    if (a.use_texture) j["texture"] = texture_report;
    // The fitted model's iBUG-68 points on the scan, keyed by iBUG number (scan units).
    for (int i = 0; i < 68; ++i)
      if (r.ibug68.row(i).allFinite()) j["ibug68"][std::to_string(i + 1)] = {r.ibug68(i, 0), r.ibug68(i, 1), r.ibug68(i, 2)};
    write_file_atomically(a.report, j.dump(1) + "\n");
    written.push_back(a.report);
  }
  print_written(written);
  return 0;
}

namespace {
// "-y,-x,-z" -> the signed permutation taking old coordinates to new ones.
Eigen::Matrix3d parse_axes(const std::string& text) {
  const auto parts = split_trimmed(text, ',');
  const std::string what = "--axes \"" + text + "\"";
  if (parts.size() != 3) throw Error(what + ": give three signed axes, e.g. -y,-x,-z");
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  for (int row = 0; row < 3; ++row) {
    std::string p(parts[std::size_t(row)]);
    double sign = 1;
    if (!p.empty() && (p[0] == '-' || p[0] == '+')) {
      sign = p[0] == '-' ? -1 : 1;
      p = p.substr(1);
    }
    if (p.size() != 1 || p[0] < 'x' || p[0] > 'z') throw Error(what + ": '" + std::string(parts[std::size_t(row)]) + "' is not one of x y z -x -y -z");
    A(row, p[0] - 'x') = sign;
  }
  if ((A.cwiseAbs().colwise().sum().array() != 1).any()) throw Error(what + ": each of x, y, z must appear once");
  if (A.determinant() < 0)
    throw Error(what + " mirrors the mesh (determinant -1), which would turn the face inside out; negate one more axis");
  return A;
}

Eigen::RowVector3d parse_vector3(const std::string& text, const std::string& option) {
  const auto parts = split_trimmed(text, ',');
  if (parts.size() != 3) throw Error(option + " \"" + text + "\": give X,Y,Z");
  Eigen::RowVector3d v;
  for (int i = 0; i < 3; ++i) {
    double x = 0;
    if (!parse_number(parts[std::size_t(i)], x) || !std::isfinite(x))
      throw Error(option + " \"" + text + "\": '" + std::string(parts[std::size_t(i)]) + "' is not a number");
    v[i] = x;
  }
  return v;
}
}  // namespace

int run_convert(const ConvertArgs& a) {
  io::ReadOptions ro;
  ro.gltf_mesh = a.gltf_mesh;
  ro.morph_target = a.morph_target;
  Mesh mesh = io::read_mesh(a.in, ro);
  if (!a.units.empty()) {
    metres_per_unit(a.units);  // validates
    mesh.units = a.units;
  }
  if (!a.axes.empty()) {
    const Eigen::Matrix3d A = parse_axes(a.axes);
    mesh.V = mesh.V * A.transpose();
    for (auto& t : mesh.targets) t.D = t.D * A.transpose();
  }
  if (a.scale != 1) {
    if (!(a.scale > 0) || !std::isfinite(a.scale)) throw Error("--scale must be a positive number");
    mesh.V *= a.scale;
    for (auto& t : mesh.targets) t.D *= a.scale;
  }
  if (!a.translate.empty()) mesh.V.rowwise() += parse_vector3(a.translate, "--translate");
  io::WriteOptions wo;
  wo.ply_ascii = a.ascii;
  print_written(io::write_mesh(a.out, mesh, wo));
  return 0;
}

namespace {
nlohmann::ordered_json mesh_info(const Mesh& m) {
  nlohmann::ordered_json j;
  j["vertices"] = m.V.rows();
  j["triangles"] = m.F.rows();
  j["texture_coordinates"] = m.TC.rows();
  j["uv_per_vertex"] = m.has_per_vertex_uv();
  j["vertex_colours"] = m.VC.rows() > 0;
  j["texture"] = m.texture.empty() ? nlohmann::ordered_json(nullptr)
                                   : nlohmann::ordered_json({m.texture.width, m.texture.height, m.texture.channels});
  const auto b = bounds(m.V);
  j["bounds_min"] = {b(0, 0), b(0, 1), b(0, 2)};
  j["bounds_max"] = {b(1, 0), b(1, 1), b(1, 2)};
  j["units"] = m.units;
  nlohmann::ordered_json t = nlohmann::ordered_json::array();
  for (const auto& mt : m.targets) t.push_back(mt.name);
  j["morph_targets"] = t;
  return j;
}
}  // namespace

int run_info(const InfoArgs& a) {
  std::error_code ec;
  nlohmann::ordered_json j;
  const std::string ext = extension_of(a.path);
  if (fs::is_directory(a.path, ec) || a.path.filename() == "subject.json") {
    const io::Subject s = io::read_subject(a.path);
    j["subject"] = s.name;
    j["units"] = s.units;
    for (const auto& e : s.captures) {
      const io::Capture c = io::load_capture(s, e);
      auto mi = mesh_info(c.mesh);
      mi["face_size_h"] = landmarks::face_size(c.landmarks);
      j["captures"][e.name] = mi;
    }
  } else if (ext == ".json") {
    const auto l = landmarks::read_landmarks(a.path);
    j["convention"] = "facerig-48";
    j["landmarks"] = landmarks::kCount;
    j["face_size_h"] = landmarks::face_size(l);
  } else if (ext == ".pts") {
    const auto p = landmarks::read_pts(a.path);
    j["points"] = p.P.rows();
    j["ibug_first"] = p.ibug.front();
  } else if (ext == ".glb" || ext == ".gltf") {
    // A glTF: the mesh, each morph target's size, then what facerig recorded (rig metadata,
    // animation; nothing for other tools' files).
    const rig::Rig r = rig::read_rig(a.path);
    Mesh m = r.neutral;
    m.targets = r.shapes;
    j = mesh_info(m);
    nlohmann::ordered_json shapes = nlohmann::ordered_json::object();
    for (const auto& sh : r.shapes) {
      const Eigen::VectorXd len = sh.D.rowwise().norm();
      shapes[sh.name] = {{"mean_displacement", len.mean()}, {"max_displacement", len.maxCoeff()}};
    }
    if (!r.shapes.empty()) j["shapes"] = shapes;
    const nlohmann::json extras = io::read_gltf_facerig_extras(a.path);
    for (const auto& [k, v] : extras.items())
      if (k != "units") j["facerig"][k] = v;
  } else {
    j = mesh_info(io::read_mesh(a.path));
  }
  std::printf("%s\n", a.json ? j.dump().c_str() : j.dump(2).c_str());
  return 0;
}

namespace {

nlohmann::ordered_json report_json(const correspond::CorrespondResult& r) {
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
  j["time_ms"] = {{"bvh", r.bvh_ms}, {"residual", r.residual_ms}, {"correspond_total", r.total_ms}};
  j["warnings"] = r.warnings;
  return j;
}

struct Corresponded {
  correspond::CorrespondResult result;
  double read_ms = 0, write_ms = 0;
  std::vector<fs::path> written;
};

Corresponded correspond_one(const Mesh& scan, const landmarks::Landmarks& lm, const std::string& steps,
                            const std::string& source, const fs::path& out) {
  Corresponded c;
  correspond::CorrespondOptions opt;
  opt.steps = steps;
  c.result = correspond::correspond(scan, lm, opt, source);
  for (const auto& w : c.result.warnings) spdlog::warn("{}", w);
  const auto t = std::chrono::steady_clock::now();
  c.written = io::write_mesh(out, c.result.mesh);
  c.write_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  return c;
}

struct SubjectRun {
  nlohmann::ordered_json report;
  std::vector<fs::path> written;
  std::vector<correspond::CaptureResult> results;  // in capture order
};

// Every capture of a subject corresponded and written to OUT/<capture>.<format>, with the report.
SubjectRun correspond_subject(const io::Subject& s, const std::string& steps, const fs::path& out,
                              const std::string& format, bool trust_landmarks, bool quiet,
                              const std::string& method = "track") {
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
  for (auto& c : results) {
    for (const auto& w : c.result.warnings) spdlog::warn("{}", w);
    const auto t = std::chrono::steady_clock::now();
    const auto written = io::write_mesh(out / (c.name + "." + format), c.result.mesh);
    const double write_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
    auto j = report_json(c.result);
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
    j["time_ms"]["read"] = c.read_ms;
    j["time_ms"]["write"] = write_ms;
    run.report["captures"][c.name] = j;
    run.written.insert(run.written.end(), written.begin(), written.end());
    run.results.push_back(std::move(c));
  }
  return run;
}

}  // namespace

int run_correspond(const CorrespondArgs& a) {
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); };
  if (!a.subject.empty()) {
    if (!a.scan.empty()) throw Error("correspond: give a SCAN or --subject, not both");
    if (a.format != "ply" && a.format != "obj" && a.format != "glb")
      throw Error("correspond: --format must be ply, obj or glb");
    const io::Subject s = io::read_subject(a.subject);
    SubjectRun run = correspond_subject(s, a.steps, a.out, a.format, a.trust_landmarks, a.quiet, a.method);
    const fs::path rp = a.report.empty() ? a.out / "report.json" : a.report;
    write_file_atomically(rp, run.report.dump(1) + "\n");
    run.written.push_back(rp);
    print_written(run.written);
    return 0;
  }
  if (a.scan.empty()) throw Error("correspond: give a SCAN (with --landmarks) or --subject DIR");
  if (a.landmarks.empty()) throw Error("correspond: " + a.scan.string() + ": --landmarks LM.json is required");
  auto t = Clock::now();
  const Mesh scan = io::read_mesh(a.scan);
  const landmarks::Landmarks lm = landmarks::read_landmarks(a.landmarks);
  const double read_ms = ms(t);
  Corresponded c = correspond_one(scan, lm, a.steps, a.scan.string() + " with " + a.landmarks.string(), a.out);
  if (!a.report.empty()) {
    auto j = report_json(c.result);
    j["scan"] = a.scan.string();
    j["landmarks"] = a.landmarks.string();
    j["time_ms"]["read"] = read_ms;
    j["time_ms"]["write"] = c.write_ms;
    write_file_atomically(a.report, j.dump(1) + "\n");
    c.written.push_back(a.report);
  }
  print_written(c.written);
  return 0;
}

namespace {
int run_build_average(const BuildArgs& a) {
  std::vector<io::Subject> subjects;
  std::vector<int> subject_of(a.average.size(), -1);
  int captures = 0;
  for (std::size_t i = 0; i < a.average.size(); ++i)
    if (!(fs::is_regular_file(a.average[i]) && a.average[i].extension() == ".glb")) {
      subject_of[i] = int(subjects.size());
      subjects.push_back(io::read_subject(a.average[i]));
      captures += int(subjects.back().captures.size());
    }
  Progress progress("build", captures, a.quiet);
  int done_before = 0;
  std::vector<rig::Rig> rigs;
  std::vector<std::string> names;
  nlohmann::ordered_json builds = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < a.average.size(); ++i) {
    std::string name;
    if (subject_of[i] < 0) {
      rigs.push_back(rig::read_rig(a.average[i]));
      name = a.average[i].stem().string();
    } else {
      const io::Subject& s = subjects[std::size_t(subject_of[i])];
      rig::BuildResult b = rig::build_rig(s, {}, [&](int done, int) { progress.update(done_before + done); });
      done_before += int(s.captures.size());
      rigs.push_back(std::move(b.rig));
      name = s.name.empty() ? a.average[i].filename().string() : s.name;
      builds[name] = std::move(b.report);
    }
    for (const auto& other : names)
      if (other == name) {
        name += '-';
        name += std::to_string(i + 1);
      }
    names.push_back(name);
  }
  rig::AverageResult avg = rig::average_rigs(rigs, names);
  rig::write_rig(a.out, avg.rig);
  std::vector<fs::path> written{a.out};
  if (!a.report.empty()) {
    avg.report["builds"] = std::move(builds);
    write_file_atomically(a.report, avg.report.dump(1) + "\n");
    written.push_back(a.report);
  }
  print_written(written);
  return 0;
}
}  // namespace

int run_build(const BuildArgs& a) {
  if (!a.average.empty()) {
    if (a.detect_landmarks || !a.model.empty()) throw Error("build: --detect-landmarks is for one subject, not --average");
    return run_build_average(a);
  }
  if (a.subject.empty()) throw Error("build: give a subject folder, or --average with several");
  if (a.detect_landmarks != !a.model.empty()) throw Error("build: --detect-landmarks and --model go together");
  io::Subject s = io::read_subject(a.subject, a.detect_landmarks);
  std::shared_ptr<SubjectDetector> detector;
  if (a.detect_landmarks) {
    detector = std::make_shared<SubjectDetector>();
    detector->model = read_template_model(a.model);
    detector->model_path = a.model;
    detector->out_dir = a.out.parent_path() / (a.out.stem().string() + "-landmarks");
    s.detect_landmarks = [detector](const std::string& name, const fs::path& file, const Mesh& m, const geometry::MeshQuery& q,
                                    const std::string& source) { return (*detector)(name, file, m, q, source); };
  }
  Progress progress("build", int(s.captures.size()), a.quiet);
  rig::BuildOptions opt;
  opt.trust_landmarks = a.trust_landmarks;
  opt.correspond.method = a.method;
  rig::BuildResult b = rig::build_rig(s, opt, progress.callback());
  rig::write_rig(a.out, b.rig);
  std::vector<fs::path> written{a.out};
  if (detector) {
    b.report["detected_landmarks"] = detector->report;
    for (const auto& [name, entry] : detector->report.items()) written.push_back(entry["file"].get<std::string>());
  }
  if (!a.report.empty()) {
    write_file_atomically(a.report, b.report.dump(1) + "\n");
    written.push_back(a.report);
  }
  print_written(written);
  return 0;
}

int run_pose(const PoseArgs& a) {
  const rig::Weights w = rig::parse_weights(a.weights);
  rig::Rig r = rig::read_rig(a.rig);
  Mesh face = r.neutral;
  try {
    face.V = rig::pose(r, w);
  } catch (const Error& e) {
    throw file_error(a.rig, e.what());
  }
  print_written(io::write_mesh(a.out, face));
  return 0;
}

int run_animate(const AnimateArgs& a) {
  if (a.curve != "linear" && a.curve != "smooth") throw Error("--curve must be linear or smooth");
  const auto keys = rig::parse_keys(a.keys);
  const rig::Rig r = rig::read_rig(a.rig);
  io::MorphAnimation anim;
  try {
    anim = rig::animate(r, keys, a.fps, a.curve == "smooth" ? rig::Curve::smooth : rig::Curve::linear);
  } catch (const Error& e) {
    throw file_error(a.rig, e.what());
  }
  anim.name = "keys: " + a.keys;
  rig::write_animated_rig(a.out, r, anim, {{"keys", a.keys}, {"fps", a.fps}, {"curve", a.curve}});
  print_written({a.out});
  return 0;
}

namespace {
// A rig (.glb: neutral + shapes) or any mesh (its morph targets become shapes).
rig::Rig read_face(const fs::path& path) {
  const std::string ext = extension_of(path);
  if (ext == ".glb" || ext == ".gltf") return rig::read_rig(path);
  rig::Rig r;
  r.neutral = io::read_mesh(path);
  r.shapes = std::move(r.neutral.targets);
  r.neutral.targets.clear();
  return r;
}
}  // namespace

int run_average(const AverageArgs& a) {
  if (a.faces.size() < 2) throw Error("average: give two or more faces");
  if (a.texture_size < 16 || a.texture_size > 8192) throw Error("average: --texture-size must be 16 to 8192");
  std::vector<Mesh> faces;
  std::vector<std::string> names;
  Progress progress("read", int(a.faces.size()), a.quiet);
  for (const auto& p : a.faces) {
    faces.push_back(read_face(p).neutral);
    std::string name = p.stem().string();
    for (const auto& other : names)
      if (other == name) name = p.string();
    names.push_back(name);
    progress.update(int(faces.size()));
  }
  progress.done();
  caricature::AverageOptions o;
  o.with_scale = a.scale;
  o.texture_size = a.texture_size;
  const caricature::FaceAverage avg = caricature::average_faces(faces, names, o);
  nlohmann::json extras;
  extras["average"] = {{"of", names}, {"with_scale", a.scale}, {"component_rms_mm", avg.deviations},
                       {"note", "morph targets pc1.. are principal components, each one standard deviation; component_rms_mm: its RMS displacement per vertex"}};
  io::write_glb(a.out, avg.mesh, extras);
  std::vector<fs::path> written{a.out};
  if (!a.report.empty()) {
    write_file_atomically(a.report, avg.report.dump(1) + "\n");
    written.push_back(a.report);
  }
  print_written(written);
  return 0;
}

namespace {
// The alignment an average was made with (facerig average records it), unless told.
bool caricature_scale(const fs::path& average, const std::string& align) {
  if (align == "rigid") return false;
  if (align == "similarity") return true;
  if (!align.empty()) throw Error("--align must be rigid or similarity, not \"" + align + "\"");
  const auto extras = io::read_gltf_facerig_extras(average);
  if (extras.contains("average") && extras["average"].contains("with_scale"))
    return extras["average"]["with_scale"].get<bool>();
  return true;
}
}  // namespace

int run_caricature(const CaricatureArgs& a) {
  rig::Rig face = read_face(a.face);
  const Mesh average = io::read_mesh(a.average);  // its morph targets are the pc* components
  caricature::CaricatureOptions o;
  o.factor = a.factor;
  o.pca = a.pca;
  o.with_scale = caricature_scale(a.average, a.align);
  try {
    face.neutral.V = caricature::caricature(face.neutral, average, o);
  } catch (const Error& e) {
    throw file_error(a.face, e.what());
  }
  // A rig stays a rig: its shapes ride on the new neutral.
  const std::string ext = extension_of(a.out);
  if (ext == ".glb" && !face.shapes.empty()) {
    face.metadata["caricature"] = {{"average", a.average.string()}, {"factor", a.factor}, {"pca", a.pca}};
    rig::write_rig(a.out, face);
    print_written({a.out});
  } else {
    print_written(io::write_mesh(a.out, face.neutral));
  }
  return 0;
}

int run_transfer(const TransferArgs& a) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const transfer::Method method = transfer::parse_method(a.method);
  const rig::Rig base = rig::read_rig(a.base);
  if (base.shapes.empty()) throw file_error(a.base, "has no shapes to transfer");
  rig::Rig target;
  nlohmann::ordered_json report;
  const std::string ext = extension_of(a.to);
  if (a.detect_landmarks != !a.model.empty()) throw Error("transfer: --detect-landmarks and --model go together");
  if (!a.units.empty()) {
    try {
      metres_per_unit(a.units);
    } catch (const Error& e) {
      throw Error(std::string("transfer --units: ") + e.what());
    }
  }
  fs::path detected_file;
  if (a.landmarks.empty() && !a.detect_landmarks) {
    // Already in template topology: a rig, or a mesh from correspond / reconstruct.
    target = read_face(a.to);
    if (target.neutral.V.rows() != base.neutral.V.rows() || target.neutral.F != base.neutral.F)
      throw file_error(a.to, "is not in template topology (" + std::to_string(target.neutral.V.rows()) +
                                 " vertices); give the scan's landmarks with --landmarks to put it into correspondence");
    report["target"] = "template topology as given";
  } else {
    Mesh scan = io::read_mesh(a.to);
    landmarks::Landmarks lm;
    std::unique_ptr<geometry::MeshQuery> q;  // detection's BVH, reused by the correspondence
    if (a.detect_landmarks) {
      if (scan.units.empty()) scan.units = !a.units.empty() ? a.units : base.neutral.units;
      q = std::make_unique<geometry::MeshQuery>(scan.V, scan.F);
      const reconstruct::DetectResult r = reconstruct::detect_landmarks(scan, *q, read_template_model(a.model), {}, a.to.string());
      const fs::path lm_out = a.out.parent_path() / (a.out.stem().string() + ".landmarks.json");
      write_detected(lm_out, r, a.model, a.to);
      detected_file = lm_out;
      report["detected_landmarks"] = {{"file", lm_out.string()}, {"fit_rms", r.fit_rms}, {"ms", r.ms}};
      lm = r.landmarks;
    } else {
      lm = landmarks::read_landmarks(a.landmarks);
    }
    correspond::CorrespondResult c = q ? correspond::correspond(scan, *q, lm, {}, a.to.string())
                                       : correspond::correspond(scan, lm, {}, a.to.string());
    target.neutral = std::move(c.mesh);
    target.neutral.units = scan.units;
    report["target"] = "corresponded from the scan";
    report["correspondence"] = report_json(c);
  }
  if (!a.units.empty()) {
    metres_per_unit(a.units);  // validates
    target.neutral.units = a.units;
  }
  if (target.neutral.units.empty()) target.neutral.units = base.neutral.units;
  transfer::TransferResult t;
  try {
    t = transfer::transfer_shapes(base, target.neutral, method);
  } catch (const Error& e) {
    throw file_error(a.to, e.what());
  }
  // A rig keeps its own shapes and gains the base's others.
  int kept = 0;
  for (auto& s : t.shapes) {
    if (target.find(s.name)) {
      ++kept;
      continue;
    }
    target.shapes.push_back(std::move(s));
  }
  target.metadata["convention"] = "facerig-48";
  target.metadata["transfer"] = {{"base", a.base.string()}, {"method", a.method}, {"target", a.to.string()}};
  rig::write_rig(a.out, target);
  std::vector<fs::path> written{a.out};
  if (!detected_file.empty()) written.push_back(detected_file);
  report["transfer"] = t.report;
  report["own_shapes_kept"] = kept;
  report["ms"] = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  if (!a.report.empty()) {
    write_file_atomically(a.report, report.dump(1) + "\n");
    written.push_back(a.report);
  }
  print_written(written);
  return 0;
}

int run_speak(const SpeakArgs& a) {
  std::string text = a.text;
  if (!a.text_file.empty()) {
    if (!text.empty()) throw Error("speak: give the text or --text-file, not both");
    text = read_file(a.text_file);
  }
  rig::Rig r = rig::read_rig(a.rig);
  if (!a.visemes.empty()) {
    // The viseme rig's shapes (another face, template topology) carried onto this face.
    const rig::Rig v = rig::read_rig(a.visemes);
    rig::Rig only;
    only.neutral = v.neutral;
    for (const auto& s : v.shapes)
      if (s.name.rfind("viseme_", 0) == 0 || s.name == "eyes_closed") only.shapes.push_back(s);
    if (only.shapes.empty()) throw file_error(a.visemes, "has no viseme_* or eyes_closed shapes");
    transfer::TransferResult t;
    try {
      t = transfer::transfer_shapes(only, r.neutral, transfer::Method::deformation);
    } catch (const Error& e) {
      throw file_error(a.rig, e.what());
    }
    for (auto& s : t.shapes) {
      if (MorphTarget* own = r.find(s.name))
        own->D = std::move(s.D);  // the given viseme set wins
      else
        r.shapes.push_back(std::move(s));
    }
  }
  // Out of the box: a rig without visemes gets the built-in ones, made on its own template.
  int builtin = 0;
  const bool complete = std::all_of(speech::viseme_names().begin(), speech::viseme_names().end(), [&](const auto& v) {
    return v == "sil" || r.find("viseme_" + v);
  }) && r.find("eyes_closed");
  if (!complete)
    for (auto& s : speech::builtin_visemes(r.neutral))
      if (!r.find(s.name)) {
        r.shapes.push_back(std::move(s));
        ++builtin;
      }
  const speech::Speech sp = speech::synthesise(text, a.lang);
  const auto cues = speech::cues_of(sp);
  speech::MotionOptions mo;
  mo.fps = a.fps;
  mo.seed = a.seed;
  for (const auto& [name, w] : rig::parse_weights(a.expression.empty() ? "" : a.expression)) {
    if (!r.find(name)) throw file_error(a.rig, "has no shape \"" + name + "\" for --expression");
    mo.expression[name] = w;
  }
  const speech::Tracks tracks = speech::motion_tracks(sp, cues, mo);
  std::vector<std::string> missing;
  for (const auto& v : speech::viseme_names())
    if (v != "sil" && !r.find("viseme_" + v)) missing.push_back("viseme_" + v);
  if (!missing.empty()) throw Error("speak: viseme shapes missing: " + missing[0]);  // built-ins fill every gap
  if (builtin > 0 && !a.quiet)
    std::printf("%s: %d shapes built in on the template (jaw, lips, eyelids): the rig had none of them\n",
                a.rig.filename().string().c_str(), builtin);

  const fs::path wav = a.out.string() + ".wav", json = a.out.string() + ".visemes.json", glb = a.out.string() + ".glb";
  speech::write_wav(wav, sp);
  nlohmann::ordered_json j;
  j["audio"] = wav.filename().string();
  j["duration"] = sp.duration();
  j["language"] = a.lang;
  j["text"] = text;
  j["cues"] = nlohmann::ordered_json::array();
  for (const auto& c : cues)
    j["cues"].push_back({{"start", c.start}, {"end", c.end}, {"viseme", c.viseme}, {"phoneme", c.phoneme}});
  j["fps"] = tracks.fps;
  for (const auto& [name, w] : tracks.weights) j["tracks"][name] = w;
  write_file_atomically(json, j.dump() + "\n");
  io::MorphAnimation anim;
  anim.name = "speech: " + text.substr(0, 60);
  anim.weights = Eigen::MatrixXd::Zero(tracks.frames, Eigen::Index(r.shapes.size()));
  for (int f = 0; f < tracks.frames; ++f) anim.times.push_back(f / tracks.fps);
  for (std::size_t k = 0; k < r.shapes.size(); ++k)
    if (auto it = tracks.weights.find(r.shapes[k].name); it != tracks.weights.end())
      for (int f = 0; f < tracks.frames; ++f) anim.weights(f, Eigen::Index(k)) = it->second[std::size_t(f)];
  rig::write_animated_rig(glb, r, anim, {{"text", text}, {"language", a.lang}, {"fps", tracks.fps}, {"audio", wav.filename().string()}});
  std::vector<fs::path> written{wav, json, glb};
  if (a.video) {
    const fs::path mp4 = a.out.string() + ".mp4";
    render::VideoOptions vo;
    vo.fps = a.fps;
    vo.audio = wav;
    Progress progress("video", 1, a.quiet);
    render::write_video(mp4, r, anim, vo, progress.callback());
    progress.done();
    written.push_back(mp4);
  }
  print_written(written);
  return 0;
}

int run_model_build(const ModelArgs& a) {
  std::vector<Mesh> faces;
  std::vector<std::string> names;
  std::vector<rig::Rig> rigs;
  for (const auto& p : a.faces) {
    rigs.push_back(read_face(p));
    faces.push_back(rigs.back().neutral);
    names.push_back(p.stem().string());
  }
  reconstruct::FaceModel m = reconstruct::model_from_faces(faces, names, a.max_modes, a.scale);
  // Rigs bring their expressions: the model fits a scan that smiles (landmarks detect).
  for (std::size_t i = 0; i < rigs.size(); ++i)
    if (rigs[i].neutral.V.rows() != m.mean.V.rows()) throw file_error(a.faces[i], "is not in the others' topology");
  reconstruct::set_expressions_from_rigs(m, rigs);
  reconstruct::write_model(a.out, m);
  print_written({a.out});
  return 0;
}

int run_model_import(const ModelArgs& a) {
  if (a.ict.empty() == a.sfm.empty()) throw Error("model import: give --ict DIR or --sfm SHAPE.bin");
  Progress progress("import", 1, a.quiet);
  const reconstruct::FaceModel m =
      !a.ict.empty() ? reconstruct::import_ict_model(a.ict, a.max_modes, progress.callback(), a.expressions)
                     : reconstruct::import_sfm_model(a.sfm, a.expressions, a.max_modes);
  progress.done();
  reconstruct::write_model(a.out, m);
  const auto rms = m.mode_rms();
  std::printf("%zu modes; the first moves the face by %.2f mm RMS, the last by %.2f\n", m.modes.size(),
              rms.empty() ? 0.0 : rms.front(), rms.empty() ? 0.0 : rms.back());
  print_written({a.out});
  return 0;
}

int run_reconstruct(const ReconstructArgs& a) {
  reconstruct::ReconstructOptions o;
  if (a.camera == "orthographic") o.fit.camera = reconstruct::Camera::Kind::orthographic;
  else if (a.camera == "perspective") o.fit.camera = reconstruct::Camera::Kind::perspective;
  else throw Error("reconstruct: --camera is orthographic or perspective, not '" + a.camera + "'");
  if (o.fit.camera == reconstruct::Camera::Kind::perspective && !(a.focal > 0))
    throw Error("reconstruct: --camera perspective needs --focal PIXELS");
  if (!(a.sigma > 0)) throw Error("reconstruct: --sigma must be positive");
  if (a.texture_size < 16 || a.texture_size > 8192) throw Error("reconstruct: --texture-size must be 16..8192");
  o.fit.focal = a.focal;
  o.fit.sigma = a.sigma;
  o.fit.contour_sigma_factor = a.contour_sigma;
  o.fit.max_modes = a.max_modes;
  o.texture_size = a.texture_size;
  const landmarks::Points2D pts = landmarks::read_pts(a.landmarks);
  const Image photo = read_image(a.photo);
  const reconstruct::FaceModel model = reconstruct::read_model(a.model);
  if (model.mean.V.rows() != 9648)
    throw file_error(a.model, "is not in template topology (" + std::to_string(model.mean.V.rows()) + " vertices, the template 9648)");
  const reconstruct::Reconstruction r = reconstruct::reconstruct(model, photo, pts, o, a.photo.string());
  std::vector<fs::path> written = io::write_mesh(a.out, r.face);
  const Eigen::VectorXd e = r.fit.errors();
  std::printf("fitted %zu landmarks with %lld modes: reprojection %.2f px mean, %.2f px max; yaw %.1f, pitch %.1f, roll %.1f deg\n",
              r.fit.ibug.size(), static_cast<long long>(r.fit.coefficients.size()), e.mean(), e.maxCoeff(),
              r.fit.camera.yaw_pitch_roll().x(), r.fit.camera.yaw_pitch_roll().y(), r.fit.camera.yaw_pitch_roll().z());
  std::printf("texture: %.0f %% from the photo, %.0f %% mirrored, %.0f %% from the mean; fit %.1f ms, texture %.0f ms\n",
              100 * r.texture.seen, 100 * r.texture.mirrored, 100 * r.texture.filled, r.fit.ms, r.texture_ms);
  if (!a.report.empty()) {
    auto j = reconstruction_report(r);
    j["photo"] = a.photo.string();
    j["landmarks_file"] = a.landmarks.string();
    j["model"] = a.model.string();
    write_file_atomically(a.report, j.dump(1) + "\n");
    written.push_back(a.report);
  }
  print_written(written);
  return 0;
}

namespace {

// The mesh turned into the landmarks' frame and drawn from `view`, with each point as a dot
// (red; the compared set blue, joined to the first by a line). Dots are not depth-tested:
// from the side, points on the far side show through.
Image render_with_landmarks(render::Renderer& ren, const Mesh& mesh, const Eigen::MatrixXd& V, const fs::path& lm_path,
                            const fs::path& compare_path, render::View view) {
  const landmarks::Landmarks lm = landmarks::read_landmarks(lm_path);
  std::optional<landmarks::Landmarks> other;
  if (!compare_path.empty()) other = landmarks::read_landmarks(compare_path);
  const Eigen::Matrix3d R = landmarks::face_axes(lm);
  const Eigen::RowVector3d c = lm.P.colwise().mean();
  auto turn = [&](const Eigen::MatrixXd& P) -> Eigen::MatrixXd { return (P.rowwise() - c) * R.transpose(); };
  const Eigen::MatrixXd Vt = turn(V);
  Mesh turned = mesh;
  turned.V = Vt;
  ren.set_mesh(turned);
  // Frame the face the landmarks span (a scan may hold shoulders and hair), with room around it.
  const Eigen::MatrixXd L = turn(lm.P);
  Eigen::Matrix<double, 2, 3> box;
  const Eigen::RowVector3d lo = L.colwise().minCoeff(), hi = L.colwise().maxCoeff(), pad = 0.25 * (hi - lo);
  box.row(0) = lo - pad;
  box.row(1) = hi + pad;
  const render::Camera cam = render::frame_camera(box, view, double(ren.width()) / double(ren.height()));
  render::Segments lines;
  if (other) {
    lines.A = L;
    lines.B = turn(other->P);
    lines.colour = {0.1f, 0.2f, 0.9f};
  }
  Image im = ren.draw(cam, Vt, {}, other ? &lines : nullptr);
  const double dot = std::max(2.0, ren.height() / 160.0);
  auto draw_points = [&](const Eigen::MatrixXd& P, render::Rgb colour) {
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const Eigen::Vector4f clip = cam.projection * cam.view * Eigen::Vector4f(float(P(i, 0)), float(P(i, 1)), float(P(i, 2)), 1.f);
      if (clip.w() <= 0) continue;
      const double x = (double(clip.x() / clip.w()) + 1) / 2 * im.width, y = (1 - double(clip.y() / clip.w())) / 2 * im.height;
      render::fill_rect(im, int(x - dot), int(y - dot), int(2 * dot + 1), int(2 * dot + 1), colour);
    }
  };
  if (other) draw_points(turn(other->P), {30, 60, 230});
  draw_points(L, {230, 20, 20});
  return im;
}

}  // namespace

int run_render(const RenderArgs& a) {
  const render::View view = render::parse_view(a.view);
  const int modes = int(!a.sheet.empty()) + int(!a.video.empty());
  if (modes > 1) throw Error("render: give --sheet or --video, not both");
  if (a.video.empty() && a.out.empty()) throw Error("render: say where the picture goes with -o IMG.png");
  if (!a.video.empty() && !a.weights.empty()) throw Error("render: --weights poses a picture; a video follows the animation");
  if (!a.landmarks.empty() && modes > 0) throw Error("render: --landmarks draws on a picture, not on a sheet or video");
  if (!a.compare.empty() && a.landmarks.empty()) throw Error("render: --compare needs --landmarks, the set it is compared with");
  const rig::Rig r = read_face(a.in);
  if (!a.video.empty()) {
    const auto anim = io::read_gltf_animation(a.in);
    if (!anim) throw file_error(a.in, "has no animation of morph weights (make one with facerig animate)");
    render::VideoOptions vo;
    if (!a.size.empty()) std::tie(vo.width, vo.height) = render::parse_size(a.size);
    vo.fps = a.fps;
    vo.view = view;
    vo.audio = a.audio;
    Progress progress("render", 1, a.quiet);
    const auto res = render::write_video(a.video, r, *anim, vo, progress.callback());
    progress.done();
    std::printf("wrote %s (%d frames, %.2f s at %g fps, %.0f fps rendered)\n", a.video.string().c_str(), res.frames,
                res.seconds, a.fps, res.frames / std::max(1e-9, res.render_ms / 1000));
    return 0;
  }
  Image im;
  if (a.sheet == "caricature") {
    if (a.average.empty()) throw Error("render --sheet caricature: give the average face with --average AVG.glb");
    render::SheetOptions so;
    if (!a.size.empty()) std::tie(so.cell_width, so.cell_height) = render::parse_size(a.size);
    so.view = view;
    std::vector<double> factors;
    for (const auto& f : split_trimmed(a.factors, ',')) {
      double v = 0;
      if (!parse_number(f, v)) throw Error("--factors \"" + a.factors + "\": '" + std::string(f) + "' is not a number");
      factors.push_back(v);
    }
    const Mesh average = io::read_mesh(a.average);
    try {
      im = render::caricature_sheet(r.neutral, average, factors, caricature_scale(a.average, ""), a.pca, so);
    } catch (const Error& e) {
      throw file_error(a.in, e.what());
    }
  } else if (!a.sheet.empty()) {
    render::SheetOptions so;
    if (!a.size.empty()) std::tie(so.cell_width, so.cell_height) = render::parse_size(a.size);
    so.view = view;
    for (const auto& n : split_trimmed(a.shapes, ',')) so.shapes.emplace_back(n);
    so.vector_scale = a.vector_scale;
    try {
      im = render::figure_sheet(r, render::parse_sheet(a.sheet), so);
    } catch (const Error& e) {
      throw file_error(a.in, e.what());
    }
  } else {
    auto [w, h] = a.size.empty() ? std::pair{640, 480} : render::parse_size(a.size);
    Eigen::MatrixXd V = r.neutral.V;
    if (!a.weights.empty()) {
      try {
        V = rig::pose(r, rig::parse_weights(a.weights));
      } catch (const Error& e) {
        throw file_error(a.in, e.what());
      }
    }
    render::Renderer ren(w, h);
    if (a.landmarks.empty()) {
      ren.set_mesh(r.neutral);
      im = ren.draw(render::frame_camera(bounds(V), view, double(w) / double(h)), V);
    } else {
      im = render_with_landmarks(ren, r.neutral, V, a.landmarks, a.compare, view);
    }
  }
  write_image(a.out, im);
  print_written({a.out});
  return 0;
}

int run_demo(const DemoArgs& a) {
  std::printf("facerig demo: everything below runs on facerig's own sample data\n\n");
  std::printf("1. sample subject (synthetic face, neutral + 6 expressions, range-scan-like)\n");
  const fs::path subject_dir = a.out / "sample";
  {
    Progress progress("   sample", 7, a.quiet);
    sample::SampleOptions opt;
    opt.seed = a.seed;
    sample::write_sample_subject(subject_dir, opt, progress.callback());
  }
  std::printf("   wrote %s\n\n", (subject_dir / "subject.json").string().c_str());

  std::printf("2. read the subject back and check it\n");
  const io::Subject s = io::read_subject(subject_dir);
  std::printf("   %-9s %8s %9s %10s %9s\n", "capture", "vertices", "triangles", "texture", "h (mm)");
  io::Capture neutral;
  for (const auto& e : s.captures) {
    io::Capture c = io::load_capture(s, e);
    const std::string tex = c.mesh.texture.empty()
                                ? (c.mesh.texture_name.empty() ? "-" : "(file)")
                                : std::to_string(c.mesh.texture.width) + "x" + std::to_string(c.mesh.texture.height);
    std::printf("   %-9s %8lld %9lld %10s %9.1f\n", e.name.c_str(), (long long)c.mesh.V.rows(),
                (long long)c.mesh.F.rows(), tex.c_str(), landmarks::face_size(c.landmarks));
    if (e.name == "neutral") neutral = std::move(c);
  }
  std::printf("   all 48 landmarks of every capture lie on their scans\n\n");

  std::printf("3. correspondence: template (48 landmarks, 74 triangles) subdivided llLL and projected\n");
  const fs::path corr_dir = a.out / "correspond";
  std::printf("   %-9s %8s %9s %8s %7s %8s %10s %8s\n", "capture", "vertices", "triangles", "missed", "flipped",
              "fallback", "resid mm", "ms");
  // Kept in memory: the drift below and the rig in step 5 use these results.
  const SubjectRun run = correspond_subject(s, "llLL", corr_dir, "ply", false, a.quiet);
  {
    for (std::size_t i = 0; i < s.captures.size(); ++i) {
      const auto& r = run.results[i].result;
      const auto& last = r.steps.back();
      std::printf("   %-9s %8lld %9lld %8d %7d %8d %10.4f %8.1f\n", s.captures[i].name.c_str(),
                  (long long)r.mesh.V.rows(), (long long)r.mesh.F.rows(), last.missed, last.flipped, last.fallback,
                  r.residual.mean, r.total_ms);
      if (s.captures[i].name == "neutral") neutral.mesh = r.mesh;
    }
    write_file_atomically(corr_dir / "report.json", run.report.dump(1) + "\n");
  }
  std::printf("   wrote %s/<capture>.ply (same 9648 vertex ids on every capture) and report.json\n\n",
              corr_dir.string().c_str());

  std::printf("   drift against the sample's ground truth (gt/): where vertex i lands vs where that skin point went\n");
  {
    const Mesh gt_neutral = io::read_mesh(subject_dir / "gt" / "neutral.gt.obj", {.load_texture = false});
    for (const auto& c : run.results) {
      const Mesh gt = io::read_mesh(subject_dir / "gt" / (c.name + ".gt.obj"), {.load_texture = false});
      const auto d = correspond::correspondence_drift(run.results.front().result.mesh.V, c.result.mesh.V, gt_neutral, gt);
      std::printf("   %-9s mean %.2f mm  p95 %.2f mm\n", c.name.c_str(), d.mean, d.p95);
    }
    std::printf("\n");
  }

  std::printf("4. the corresponded neutral as GLB (metres, units in extras), for any glTF viewer\n");
  const fs::path glb = a.out / "neutral.glb";
  io::write_glb(glb, neutral.mesh, {{"source", "facerig demo"}});
  std::printf("   wrote %s\n\n", glb.string().c_str());
  std::printf("5. rig: expressions aligned to the neutral (robust Procrustes), displacement shapes as morph targets\n");
  {
    const rig::BuildResult b = rig::rig_from_correspondence(s, run.results);  // step 3's correspondence
    const fs::path rig_path = a.out / "rig.glb";
    rig::write_rig(rig_path, b.rig);
    write_file_atomically(a.out / "rig.report.json", b.report.dump(1) + "\n");
    // The sample knows the head motion it applied (gt/truth.json, the neutral unmoved): how far
    // the removed motion puts the face from the true one, mean over the rig's vertices.
    const auto truth = nlohmann::json::parse(read_file(subject_dir / "gt" / "truth.json"));
    std::printf("   %-9s %12s %11s %15s %14s %14s\n", "shape", "motion (deg)", "true (deg)", "motion err (mm)",
                "mean disp (mm)", "max disp (mm)");
    for (const auto& [name, j] : b.report["captures"].items()) {
      if (name == "neutral") continue;
      const auto& m = j["motion_removed"];
      const auto& tm = truth["captures"][name]["rigid_motion"];
      align::RigidTransform found, real;
      for (int r = 0; r < 3; ++r) {
        found.t[r] = m["translation"][r].get<double>();
        real.t[r] = tm["translation"][r].get<double>();
        for (int c = 0; c < 3; ++c) {
          found.R(r, c) = m["rotation"][r][c].get<double>();
          real.R(r, c) = tm["rotation"][r][c].get<double>();
        }
      }
      const double err = (found.apply(b.rig.neutral.V) - real.apply(b.rig.neutral.V)).rowwise().norm().mean();
      std::printf("   %-9s %12.2f %11.2f %15.2f %14.2f %14.2f\n", name.c_str(), m["rotation_deg"].get<double>(),
                  real.rotation_degrees(), err, j["displacement"]["mean"].get<double>(), j["displacement"]["max"].get<double>());
    }
    std::printf("   wrote %s (%.0f ms from the correspondence)\n", rig_path.string().c_str(), b.report["ms"].get<double>());
    std::printf("\n6. posed faces (P_0 + sum w_k M^k) and an animation of the weights\n");
    for (const char* w : {"joy=0.5", "joy=1", "joy=0.6,surprise=0.3", "anger=0.8,disgust=0.4"}) {
      Mesh face = b.rig.neutral;
      face.V = rig::pose(b.rig, rig::parse_weights(w));
      std::string name(w);
      std::replace(name.begin(), name.end(), ',', '-');
      std::replace(name.begin(), name.end(), '=', '-');
      const fs::path posed = a.out / ("posed-" + name + ".glb");
      io::write_glb(posed, face, {{"source", std::string("facerig demo: pose ") + w}});
      std::printf("   wrote %s\n", posed.string().c_str());
    }
    const std::string keys = "0:neutral; 1:joy=1; 2:joy=1,surprise=0.3; 3:surprise=1; 4:neutral";
    io::MorphAnimation anim = rig::animate(b.rig, rig::parse_keys(keys), 30, rig::Curve::smooth);
    anim.name = "keys: " + keys;
    const fs::path anim_path = a.out / "animation.glb";
    rig::write_animated_rig(anim_path, b.rig, anim, {{"keys", keys}, {"fps", 30}, {"curve", "smooth"}});
    std::printf("   wrote %s (%zu frames at 30 fps, eased: \"%s\")\n\n", anim_path.string().c_str(), anim.times.size(),
                keys.c_str());

    std::printf("7. pictures, offscreen (OpenGL through EGL), and a video of the animation\n");
    {
      render::Renderer ren(640, 480);
      ren.set_mesh(b.rig.neutral);
      const Eigen::MatrixXd V = rig::pose(b.rig, {{"joy", 0.6}, {"surprise", 0.3}});
      const fs::path pic = a.out / "posed-joy-0.6-surprise-0.3.png";
      write_image(pic, ren.draw(render::frame_camera(bounds(V), render::View::three_quarter, 640.0 / 480.0), V));
      std::printf("   wrote %s (%s)\n", pic.string().c_str(), ren.device().c_str());
    }
    for (const char* kind : {"expressions", "heatmap", "vectors"}) {
      const fs::path sheet = a.out / (std::string("sheet-") + kind + ".png");
      write_image(sheet, render::figure_sheet(b.rig, render::parse_sheet(kind)));
      std::printf("   wrote %s (the paper's %s)\n", sheet.string().c_str(),
                  std::string(kind) == "expressions" ? "Figure 4" : std::string(kind) == "heatmap" ? "Figure 3, bottom" : "Figure 3, middle");
    }
    if (std::system("ffmpeg -version >/dev/null 2>&1") == 0) {
      const fs::path video = a.out / "animation.mp4";
      Progress progress("   video", 1, a.quiet);
      const auto res = render::write_video(video, b.rig, anim, {}, progress.callback());
      progress.done();
      std::printf("   wrote %s (%d frames, %.1f s, H.264)\n", video.string().c_str(), res.frames, res.seconds);
    } else {
      std::printf("   (no ffmpeg: the video is left out; tools/setup.sh installs it)\n");
    }
    std::printf("\n");

    std::printf("8. the face speaks (espeak-ng phonemes -> visemes built in on the template, blinks, a light smile)\n");
    SpeakArgs sa;
    sa.rig = rig_path;
    sa.text = "Hello! I am the sample face of facerig, and I can speak.";
    sa.lang = "en-us";
    sa.expression = "joy=0.3";
    sa.video = std::system("ffmpeg -version >/dev/null 2>&1") == 0;
    sa.quiet = a.quiet;
    sa.out = a.out / "speech";
    run_speak(sa);
  }
  std::printf("done: outputs in %s\n", a.out.string().c_str());
  return 0;
}

}  // namespace facerig::app
