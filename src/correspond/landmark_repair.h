// Outer-contour landmarks that sit on a scan's edge are clicks on the edge, not on the skin
// point (the true point lies where the scanner saw nothing). In an expression, such a point
// is predicted from the same person's neutral instead.
#pragma once
#include <vector>

#include "core/mesh.h"
#include "landmarks/facerig48.h"

namespace facerig::geometry {
class MeshQuery;
}

namespace facerig::correspond {

struct LandmarkRepair {
  std::vector<int> replaced;    // landmark ids moved
  std::vector<double> moved_by; // how far each moved
  double rigid_rms = 0;         // fit of the rigid alignment on the stable points
};

/// Contour landmarks (ids 0..13) of `expression` lying within `edge_fraction` * h of a
/// border of the scan (`scan_query`, where an annotator can only click the edge) are replaced by: the neutral's landmark moved by the rigid
/// motion between the two captures (Kabsch on stable points: eye corners, nose, temples,
/// forehead) plus the Gaussian-weighted non-rigid displacement of the reliable landmarks
/// near it, then put on the closest point of the scan.
LandmarkRepair repair_edge_landmarks(const landmarks::Landmarks& neutral, landmarks::Landmarks& expression,
                                     const geometry::MeshQuery& scan_query,
                                     double edge_fraction = 0.005);

}  // namespace facerig::correspond
