// Whether detected landmarks are to be trusted: a verdict from what the fit itself can see,
// so that a wrong answer is never printed as a normal result (docs/landmarks-detect.md, the
// verdict's table: how the limits separate the good fits from the bad on sim-dev).
#pragma once
#include <string>
#include <vector>

#include "reconstruct/detect.h"

namespace facerig::reconstruct {

struct VerdictLimits {
  /// The fit's trimmed RMS distance to the scan may be at most the larger of this many face
  /// sizes h and `rms_over_roughness` times the scan's own roughness (a noisier scanner leaves
  /// more). On sim-dev (64 detections, ICT and SFM models on ICT, SFM and real-person scans) the
  /// fits whose points are right (mean under 3 mm, no point over 15) leave at most 0.0021 h;
  /// every fit that went wrong left 0.0025 h or more.
  double rms_over_h = 0.0024;
  double rms_over_roughness = 2.2;  // sim-dev: roughness 0.12 mm, so 0.27 mm, the same limit
  /// The fitted size against the one the scan's units imply (when they are known): a face found
  /// 8 % larger or smaller than a face in those units is a fit gone astray (right ones: within 2 %).
  double scale_off = 0.08;
  /// Points whose local misfit exceeds this many h are named for checking (a sure fit names none).
  double point_rms_over_h = 0.004;
};

struct DetectVerdict {
  bool sure = true;
  std::vector<std::string> reasons;  // why not, in words
  std::vector<int> check;            // the points to look at first (landmark ids), worst first
};

/// The verdict on r (from detect_landmarks).
DetectVerdict judge_detection(const DetectResult& r, const VerdictLimits& limits = {});

/// "contour_r1, chin, ..." of the points to check (all 48 counted as "every point").
std::string check_list(const DetectVerdict& v);

}  // namespace facerig::reconstruct
