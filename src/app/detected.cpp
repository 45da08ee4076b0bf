#include "app/detected.h"

#include <cmath>

#include "core/error.h"

namespace facerig::app {
namespace fs = std::filesystem;

std::pair<int, nlohmann::json> confidences(const reconstruct::DetectResult& r) {
  int low_i = 0;
  nlohmann::json conf = nlohmann::json::object();
  for (int k = 0; k < landmarks::kCount; ++k) {
    if (r.confidence[std::size_t(k)] < r.confidence[std::size_t(low_i)]) low_i = k;
    conf[std::string(landmarks::names()[std::size_t(k)])] = std::round(r.confidence[std::size_t(k)] * 1000) / 1000;
  }
  return {low_i, conf};
}

nlohmann::json verdict_json(const reconstruct::DetectVerdict& v) {
  nlohmann::json check = nlohmann::json::array();
  for (int k : v.check) check.push_back(landmarks::names()[std::size_t(k)]);
  return {{"sure", v.sure}, {"reasons", v.reasons}, {"check", check}};
}

std::string unsure_message(const reconstruct::DetectVerdict& v, const fs::path& file) {
  std::string why;
  for (std::size_t i = 0; i < v.reasons.size(); ++i) why += (i ? "; " : "") + v.reasons[i];
  return "landmarks detect: not sure, check " + reconstruct::check_list(v) + " (" + why + "). The points are in " +
         file.string() + ": look at them (facerig render SCAN --landmarks " + file.filename().string() +
         ") and mend them in the studio's landmark tool";
}

void require_sure(const reconstruct::DetectVerdict& v, bool accept_unsure, const std::string& source, const fs::path& file,
                  const std::string& how_to_give) {
  if (!v.sure && !accept_unsure)
    throw UnsureError(source + ": " + unsure_message(v, file) + "; then " + how_to_give + ", or pass --accept-unsure");
}

void write_detected(const fs::path& out, const reconstruct::DetectResult& r, const fs::path& model, const fs::path& mesh) {
  landmarks::write_landmarks(out, r.landmarks, {{"detected_by", "facerig landmarks detect"}, {"model", model.filename().string()},
                                                {"mesh", mesh.filename().string()}, {"confidence", confidences(r).second}});
}

landmarks::Landmarks SubjectDetector::operator()(const std::string& name, const fs::path& mesh_file, const Mesh& scan,
                                                 const geometry::MeshQuery& q, const std::string& source) {
  const reconstruct::DetectResult r = reconstruct::detect_landmarks(scan, q, model, {}, source);
  const fs::path out = out_dir / (name + ".landmarks.json");
  {
    const std::lock_guard<std::mutex> g(lock);
    fs::create_directories(out_dir);  // only once something is detected
  }
  write_detected(out, r, model_path, mesh_file);
  const int low_i = confidences(r).first;
  const reconstruct::DetectVerdict verdict = reconstruct::judge_detection(r);
  {
    const std::lock_guard<std::mutex> g(lock);
    report[name] = {{"file", out.string()}, {"fit_rms", r.fit_rms}, {"ms", r.ms},
                    {"least_sure", landmarks::names()[std::size_t(low_i)]}, {"least_confidence", r.confidence[std::size_t(low_i)]},
                    {"verdict", verdict_json(verdict)}};
  }
  require_sure(verdict, accept_unsure, source, out, "name the file in subject.json");
  return r.landmarks;
}

}  // namespace facerig::app
