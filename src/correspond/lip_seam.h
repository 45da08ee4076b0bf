// Where closed lips meet: the inner-lip landmarks of a closed mouth put into the crease
// between the lips, so that the template's mouth opening starts where the skin parts.
//
// On a closed mouth the inner edges of the lips are hidden in the seam: an annotator (or
// sim-dev's snapping) clicks the nearest skin, often a millimetre or two onto one lip, and a
// template placed through such points lays the first rings of the upper lip onto the lower
// one. When the jaw opens those vertices stay with the wrong lip: on sim-dev surprise the three
// rings next to the mouth opening drifted 6-14 mm (ict-s003: 180 vertices, a quarter of that
// scan's mean drift). The crease is the one place the scan itself marks: the deepest point of
// the face's vertical profile between the lips, or the slit where the scanner saw nothing.
#pragma once
#include <vector>

#include "landmarks/facerig48.h"

namespace facerig::geometry {
class MeshQuery;
}

namespace facerig::correspond {

struct LipSeamOptions {
  double closed_gap = 0.04;   // a pair of inner-lip points closer than this (times h) is a closed mouth there
  double reach = 0.06;        // search the profile this far (times h) above and below the pair, at most
  double step = 0.0015;       // profile sampling step (times h)
  double parting = 0.003;     // the upper point is put this far (times h) above the crease, the lower below
};

struct LipSeamReport {
  std::vector<int> moved;          // landmark ids moved into the crease
  std::vector<double> moved_by;    // how far each moved (the landmarks' units)
};

/// For each upper/lower pair of inner-lip landmarks (lip_upper_inner_r/c/l with
/// lip_lower_inner_r/c/l) closer than `closed_gap` h, finds the crease between the lips on the
/// scan's vertical profile through the pair (face frame: landmarks::face_axes) and moves both
/// points there, the upper one `parting` h above it and the lower one below, each on the scan.
/// A slit in the scan (no return between the lips) is the crease; a profile that leaves the
/// scan or shows no valley leaves the pair as it is. An open mouth is left alone.
///
/// Inputs:
///   landmarks  the 48 points, on `scan` (changed in place)
///   scan_query  the capture's surface
LipSeamReport put_lips_in_seam(landmarks::Landmarks& landmarks, const geometry::MeshQuery& scan_query,
                               const LipSeamOptions& options = {});

}  // namespace facerig::correspond
