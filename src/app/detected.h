// Detected landmarks as the verbs keep them: written beside the output with their
// confidences, to be looked at and mended (landmarks detect, build and transfer).
#pragma once
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "geometry/mesh_query.h"
#include "landmarks/facerig48.h"
#include "reconstruct/detect.h"
#include "reconstruct/detect_verdict.h"
#include "reconstruct/model.h"

namespace facerig::app {

/// The least sure point's index, and the confidences (rounded to 0.001) by point name, as a
/// landmark file keeps them.
std::pair<int, nlohmann::json> confidences(const reconstruct::DetectResult& r);

/// The verdict as reports keep it: sure, reasons, the points to check by name.
nlohmann::json verdict_json(const reconstruct::DetectVerdict& v);

/// "landmarks detect: not sure, check POINTS (REASONS); the points are in FILE: ..." (what the
/// CLI says with exit status 3).
std::string unsure_message(const reconstruct::DetectVerdict& v, const std::filesystem::path& file);

/// For build and transfer: throws UnsureError when the verdict is not sure and the user did not
/// pass --accept-unsure: "SOURCE: landmarks detect: not sure, ...; then HOW_TO_GIVE, or pass
/// --accept-unsure" (the points already written to `file`).
void require_sure(const reconstruct::DetectVerdict& v, bool accept_unsure, const std::string& source,
                  const std::filesystem::path& file, const std::string& how_to_give);

/// Writes the detected points to `out` (facerig-48 JSON) with the model, the mesh and the
/// confidences.
void write_detected(const std::filesystem::path& out, const reconstruct::DetectResult& r,
                    const std::filesystem::path& model, const std::filesystem::path& mesh);

/// Detection for build: one model for every scan; each set of points is written to
/// out_dir/NAME.landmarks.json (the folder made once something is detected). Thread-safe:
/// captures are detected in parallel.
struct SubjectDetector {
  reconstruct::FaceModel model;
  std::filesystem::path model_path, out_dir;
  bool accept_unsure = false;  // else a capture whose verdict is "not sure" stops the build (UnsureError)
  std::mutex lock;
  nlohmann::json report = nlohmann::json::object();  // by capture name (sorted: tasks finish in any order)

  landmarks::Landmarks operator()(const std::string& name, const std::filesystem::path& mesh_file, const Mesh& scan,
                                  const geometry::MeshQuery& q, const std::string& source);
};

}  // namespace facerig::app
