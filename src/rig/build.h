// Building a rig from a subject folder: correspondence of every capture, rigid alignment
// of each expression to the neutral, displacements.
#pragma once
#include <functional>
#include <nlohmann/json.hpp>

#include "correspond/correspond.h"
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
};

/// The vertices of a template-topology mesh that expressions move least: those nearest the
/// nose bridge, eye corners, temples and nose tip (landmark vertices 0..47 give the regions).
Eigen::VectorXd stable_region_weights(const Eigen::MatrixXd& V, double elsewhere = 0.02);

/// Corresponds every capture, aligns each expression to the neutral by robust weighted
/// Procrustes on the stable region, and stores M^k = T^-1(P_k) - P_0 under the capture's name.
BuildResult build_rig(const io::Subject& subject, const BuildOptions& options = {},
                      const std::function<void(int, int)>& progress = {});

}  // namespace facerig::rig
