// Building a rig from a subject folder: correspondence of every capture, rigid alignment
// of each expression to the neutral, displacements.
#pragma once
#include <functional>
#include <map>
#include <string>
#include <nlohmann/json.hpp>

#include "align/head_motion.h"
#include "align/rigid.h"
#include "align/stable_region.h"
#include "correspond/correspond.h"
#include "correspond/subject.h"
#include "io/subject.h"
#include "rig/rig.h"

namespace facerig::rig {

struct BuildOptions {
  correspond::CorrespondOptions correspond;
  bool trust_landmarks = false;  // pin contour landmarks as given (the seed paper)
};

struct BuildResult {
  Rig rig;
  nlohmann::ordered_json report;  // per capture: correspondence counts, motion removed, sizes, times
  /// Per expression (by capture name): the head's motion T, neutral points to expression
  /// points (x_k = R x_0 + t); its inverse brought the expression home.
  std::map<std::string, align::RigidTransform> motion;
};

/// The weights rigid alignment gives the vertices expressions move least (align/stable_region.h).
using align::stable_region_weights;

/// A head motion as the reports give it (`motion_removed` in build's, `head_motion` in
/// correspond --subject's): x_k = R x_0 + t, R as `rotation` (3 by 3) and its angle, the stable
/// region's RMS, the skull points matched and their RMS (0: the face alone), rounds and time.
nlohmann::ordered_json head_motion_report(const align::HeadMotion& motion);

/// Corresponds every capture, then rig_from_correspondence.
BuildResult build_rig(const io::Subject& subject, const BuildOptions& options = {},
                      const std::function<void(int, int)>& progress = {});

/// The rig from captures already in correspondence (neutral first): each expression aligned
/// to the neutral by its head motion (CaptureResult::head, else the stable region's robust
/// Procrustes: align/head_motion.h), M^k = T^-1(P_k) - P_0
/// stored under the capture's name.
BuildResult rig_from_correspondence(const io::Subject& subject, const std::vector<correspond::CaptureResult>& captures,
                                    const BuildOptions& options = {});

}  // namespace facerig::rig
