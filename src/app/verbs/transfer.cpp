// facerig transfer: a base rig's shapes onto another face.
#include "app/verbs.h"

#include <chrono>

#include "app/output.h"
#include "app/target_face.h"
#include "core/error.h"
#include "core/files.h"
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
  options.anchor_scale = transfer::parse_anchor_scale(a.anchor_scale);
  const rig::Rig base = rig::read_rig(a.base);
  if (base.shapes.empty()) throw file_error(a.base, "has no shapes to transfer");
  TargetFace face = read_target_face({a.to, a.landmarks, a.detect_landmarks, a.model, a.accept_unsure, a.units, a.out},
                                     base.neutral, "transfer");
  rig::Rig& target = face.rig;
  nlohmann::ordered_json report = std::move(face.report);
  const fs::path detected_file = face.detected_file;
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
