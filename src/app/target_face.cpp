#include "app/target_face.h"

#include <memory>

#include "app/correspond_run.h"
#include "app/detected.h"
#include "app/inputs.h"
#include "core/error.h"
#include "correspond/correspond.h"
#include "geometry/mesh_query.h"
#include "landmarks/facerig48.h"
#include "reconstruct/detect.h"

namespace facerig::app {
namespace fs = std::filesystem;

TargetFace read_target_face(const TargetFaceArgs& a, const Mesh& template_like, const std::string& verb) {
  TargetFace t;
  if (a.detect_landmarks != !a.model.empty()) throw Error(verb + ": --detect-landmarks and --model go together");
  check_units_option(a.units, verb);
  if (a.landmarks.empty() && !a.detect_landmarks) {
    // Already in template topology: a rig, or a mesh from correspond / reconstruct.
    t.rig = read_face(a.face, a.units);
    if (t.rig.neutral.V.rows() != template_like.V.rows() || t.rig.neutral.F != template_like.F)
      throw file_error(a.face, "is not in template topology (" + std::to_string(t.rig.neutral.V.rows()) +
                                   " vertices); give the scan's landmarks with --landmarks to put it into correspondence");
    t.report["target"] = "template topology as given";
    return t;
  }
  Mesh scan = read_mesh_in_units(a.face, a.units);
  landmarks::Landmarks lm;
  std::unique_ptr<geometry::MeshQuery> q;  // detection's BVH, reused by the correspondence
  if (a.detect_landmarks) {
    q = std::make_unique<geometry::MeshQuery>(scan.V, scan.F);
    const reconstruct::DetectResult r =
        reconstruct::detect_landmarks(scan, *q, read_template_model(a.model), {}, a.face.string());
    const fs::path lm_out = a.out.parent_path() / (a.out.stem().string() + ".landmarks.json");
    write_detected(lm_out, r, a.model, a.face);
    t.detected_file = lm_out;
    const reconstruct::DetectVerdict verdict = reconstruct::judge_detection(r);
    require_sure(verdict, a.accept_unsure, a.face.string(), lm_out, "give the file with --landmarks");
    t.report["detected_landmarks_verdict"] = verdict_json(verdict);
    t.report["detected_landmarks"] = {{"file", lm_out.string()}, {"fit_rms", r.fit_rms}, {"ms", r.ms}};
    lm = r.landmarks;
  } else {
    lm = landmarks::read_landmarks(a.landmarks);
  }
  correspond::CorrespondResult c = q ? correspond::correspond(scan, *q, lm, {}, a.face.string())
                                     : correspond::correspond(scan, lm, {}, a.face.string());
  t.rig.neutral = std::move(c.mesh);
  t.rig.neutral.units = scan.units;
  t.report["target"] = "corresponded from the scan";
  t.report["correspondence"] = correspond_report(c);
  return t;
}

}  // namespace facerig::app
