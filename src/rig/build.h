// Building a rig from a subject folder: correspondence of every capture, rigid alignment
// of each expression to the neutral, displacements.
#pragma once
#include <functional>
#include <map>
#include <string>
#include <nlohmann/json.hpp>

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

/// Corresponds every capture, then rig_from_correspondence.
BuildResult build_rig(const io::Subject& subject, const BuildOptions& options = {},
                      const std::function<void(int, int)>& progress = {});

/// The rig from captures already in correspondence (neutral first): each expression aligned
/// to the neutral by robust weighted Procrustes on the stable region, M^k = T^-1(P_k) - P_0
/// stored under the capture's name.
BuildResult rig_from_correspondence(const io::Subject& subject, const std::vector<correspond::CaptureResult>& captures,
                                    const BuildOptions& options = {});

}  // namespace facerig::rig
