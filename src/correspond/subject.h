// Correspondence of every capture of a subject, the neutral first.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "align/head_motion.h"
#include "correspond/correspond.h"
#include "correspond/landmark_repair.h"
#include "correspond/track.h"
#include "io/subject.h"

namespace facerig::correspond {

struct CaptureResult {
  std::string name;
  CorrespondResult result;
  LandmarkRepair repair;  // contour landmarks predicted from the neutral (expressions only, method project)
  bool tracked = false;   // deformed from the neutral (method track) rather than projected
  TrackReport track;      // when tracked
  // The head's motion from the neutral (expressions, when the neutral's scan shows skin over
  // the skull: align/head_motion.h); a rig removes it. Empty: the face's stable region decides.
  std::optional<align::HeadMotion> head;
  double read_ms = 0;
};

/// The options every projected capture of a subject uses: with `trust_landmarks` (the seed
/// paper's pinning) each landmark stays where it was given, closed lips' inner points included
/// (no lip seam); tracking follows the same rule (TrackOptions::lip_seam).
CorrespondOptions projection_options(const CorrespondOptions& options, bool trust_landmarks);

/// Loads and corresponds every capture (the textures of all with `all_textures`, else the
/// neutral's only: a rig needs no other). Unless `trust_landmarks`, an
/// expression's contour landmarks clicked on its scan's edge are predicted from the neutral
/// (repair_edge_landmarks). `progress(done, total)` after each capture.
std::vector<CaptureResult> correspond_subject(const io::Subject& subject, const CorrespondOptions& options,
                                              bool trust_landmarks,
                                              const std::function<void(int, int)>& progress = {},
                                              bool all_textures = true);

}  // namespace facerig::correspond
