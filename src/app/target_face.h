// The face a rig's shapes go onto (transfer, arkit): in template topology as it is, or a raw
// scan put into correspondence through its landmarks, given or detected.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/mesh.h"
#include "rig/rig.h"

namespace facerig::app {

struct TargetFaceArgs {
  std::filesystem::path face;       // a rig, a corresponded or reconstructed face, or a raw scan
  std::filesystem::path landmarks;  // the scan's facerig-48 points (a raw scan)
  bool detect_landmarks = false;    // detect them instead, with `model`
  std::filesystem::path model;
  bool accept_unsure = false;       // go on when the detection is not sure
  std::string units;                // of `face` when its file does not say
  std::filesystem::path out;        // the verb's output: detected points go beside it (OUT.landmarks.json)
};

struct TargetFace {
  rig::Rig rig;                         // the face (its own shapes when it is a rig)
  nlohmann::ordered_json report;        // how it was read: "target", "correspondence", detection
  std::filesystem::path detected_file;  // written detected points, or empty
};

/// Reads `a.face`: without landmarks it must be in the template topology of `template_like`
/// (#V by 3 and its triangles), else it is a scan corresponded through `a.landmarks` or points
/// detected with `a.model` (written beside `a.out`; an unsure verdict stops unless
/// `a.accept_unsure`). `verb` names the command in messages.
TargetFace read_target_face(const TargetFaceArgs& a, const Mesh& template_like, const std::string& verb);

}  // namespace facerig::app
