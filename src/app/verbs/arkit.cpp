// facerig arkit: ARKit's 52 blendshapes on any face, transferred from a source that has them.
#include "app/verbs.h"

#include <chrono>

#include "app/output.h"
#include "app/target_face.h"
#include "core/error.h"
#include "rig/arkit.h"
#include "rig/rig.h"
#include "transfer/transfer.h"

namespace facerig::app {

int run_arkit(const ArkitArgs& a) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  // The source: a face in template topology with ARKit-named shapes (ICT-FaceKit's model).
  const std::filesystem::path source_path = a.source.empty() ? a.model : a.source;
  if (source_path.empty())
    throw Error("arkit: give --source SHAPES.glb, a face in template topology with ARKit's shapes: ICT-FaceKit's, "
                "made by `facerig model import --ict ICT_DIR --expressions ICT_DIR/expressions -o ict.glb`");
  const rig::Rig source = rig::read_rig(source_path);
  rig::ArkitShapes arkit = rig::arkit_shapes(source.shapes, source.neutral.V.rows());
  if (int(arkit.missing.size()) == rig::kArkitCount)
    throw file_error(source_path, "has none of ARKit's 52 shapes (eyeBlinkLeft or eyeBlink_L, jawOpen, ...): make it "
                                  "with `facerig model import --ict ICT_DIR --expressions ICT_DIR/expressions`");
  rig::Rig base;
  base.neutral = source.neutral;
  for (std::size_t k = 0; k < arkit.shapes.size(); ++k)
    if (!arkit.from[k].empty()) base.shapes.push_back(arkit.shapes[k]);

  TargetFace face = read_target_face({a.face, a.landmarks, a.detect_landmarks, a.model, a.accept_unsure, a.units, a.out},
                                     base.neutral, "arkit");
  transfer::TransferOptions options;
  options.method = transfer::parse_method(a.method);
  options.anchor_scale = transfer::parse_anchor_scale(a.anchor_scale);
  options.smoothing = a.smoothing;
  transfer::TransferResult t =
      naming_file(a.face, [&] { return transfer::transfer_shapes(base, face.rig.neutral, options); });

  // The 52 in Apple's order (a rig's own shape of that name kept; one no source gave is zero),
  // then the face's other shapes (visemes, eyes_closed), then eyes_closed when it had none.
  rig::Rig out;
  out.neutral = face.rig.neutral;
  int own = 0;
  for (std::size_t k = 0; k < arkit.shapes.size(); ++k) {
    const std::string name(rig::arkit_names()[k]);
    if (const MorphTarget* mine = face.rig.find(name)) {
      out.shapes.push_back(*mine), ++own;
      continue;
    }
    MorphTarget s{name, Eigen::MatrixXd::Zero(out.neutral.V.rows(), 3)};
    for (auto& moved : t.shapes)
      if (moved.name == name) s.D = std::move(moved.D);
    out.shapes.push_back(std::move(s));
  }
  for (const auto& s : face.rig.shapes)
    if (rig::arkit_index(s.name) < 0) out.shapes.push_back(s);
  if (!out.find("eyes_closed"))  // conventions.md: both eyes closed, for blinks in speech
    out.shapes.push_back({"eyes_closed", out.find("eyeBlinkLeft")->D + out.find("eyeBlinkRight")->D});
  out.metadata = face.rig.metadata.is_object() ? face.rig.metadata : nlohmann::json::object();
  out.metadata["convention"] = "facerig-48";
  nlohmann::ordered_json from = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < arkit.from.size(); ++k)
    from[std::string(rig::arkit_names()[k])] = arkit.from[k].empty() ? "missing (zero)" : arkit.from[k];
  out.metadata["arkit"] = {{"source", source_path.string()}, {"method", a.method}, {"missing", arkit.missing}};
  rig::write_rig(a.out, out);

  Written written{{a.out}};
  if (!face.detected_file.empty()) written.add(face.detected_file);
  nlohmann::ordered_json report = std::move(face.report);
  report["arkit"] = {{"source", source_path.string()}, {"shapes", rig::kArkitCount}, {"own_shapes_kept", own},
                     {"missing", arkit.missing}, {"from", from}};
  report["transfer"] = t.report;
  report["ms"] = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  written.report(a.report, report);
  for (const auto& m : arkit.missing)
    std::fprintf(stderr, "arkit: %s: the source has no such shape; written as a zero shape\n", m.c_str());
  return written.print();
}

}  // namespace facerig::app
