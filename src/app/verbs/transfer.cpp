// facerig transfer: a base rig's shapes onto another face.
#include "app/verbs.h"

#include <chrono>
#include <memory>

#include "app/correspond_run.h"
#include "app/detected.h"
#include "app/inputs.h"
#include "app/output.h"
#include "core/error.h"
#include "core/files.h"
#include "correspond/correspond.h"
#include "geometry/mesh_query.h"
#include "io/mesh_io.h"
#include "landmarks/facerig48.h"
#include "reconstruct/detect.h"
#include "rig/rig.h"
#include "transfer/transfer.h"

namespace facerig::app {
namespace fs = std::filesystem;

int run_transfer(const TransferArgs& a) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  transfer::TransferOptions options;
  options.method = transfer::parse_method(a.method);
  options.smoothing = a.smoothing;
  options.anchor = a.anchor;
  const rig::Rig base = rig::read_rig(a.base);
  if (base.shapes.empty()) throw file_error(a.base, "has no shapes to transfer");
  rig::Rig target;
  nlohmann::ordered_json report;
  const std::string ext = extension_of(a.to);
  if (a.detect_landmarks != !a.model.empty()) throw Error("transfer: --detect-landmarks and --model go together");
  check_units_option(a.units, "transfer");
  fs::path detected_file;
  if (a.landmarks.empty() && !a.detect_landmarks) {
    // Already in template topology: a rig, or a mesh from correspond / reconstruct.
    target = read_face(a.to, a.units);
    if (target.neutral.V.rows() != base.neutral.V.rows() || target.neutral.F != base.neutral.F)
      throw file_error(a.to, "is not in template topology (" + std::to_string(target.neutral.V.rows()) +
                                 " vertices); give the scan's landmarks with --landmarks to put it into correspondence");
    report["target"] = "template topology as given";
  } else {
    Mesh scan = read_mesh_in_units(a.to, a.units);
    landmarks::Landmarks lm;
    std::unique_ptr<geometry::MeshQuery> q;  // detection's BVH, reused by the correspondence
    if (a.detect_landmarks) {
      q = std::make_unique<geometry::MeshQuery>(scan.V, scan.F);
      const reconstruct::DetectResult r = reconstruct::detect_landmarks(scan, *q, read_template_model(a.model), {}, a.to.string());
      const fs::path lm_out = a.out.parent_path() / (a.out.stem().string() + ".landmarks.json");
      write_detected(lm_out, r, a.model, a.to);
      detected_file = lm_out;
      const reconstruct::DetectVerdict verdict = reconstruct::judge_detection(r);
      require_sure(verdict, a.accept_unsure, a.to.string(), lm_out, "give the file with --landmarks");
      report["detected_landmarks_verdict"] = verdict_json(verdict);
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
    report["correspondence"] = correspond_report(c);
  }
  transfer::TransferResult t = naming_file(a.to, [&] { return transfer::transfer_shapes(base, target.neutral, options); });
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
  Written written{{a.out}};
  if (!detected_file.empty()) written.add(detected_file);
  report["transfer"] = t.report;
  report["own_shapes_kept"] = kept;
  report["ms"] = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  written.report(a.report, report);
  return written.print();
}


}  // namespace facerig::app
