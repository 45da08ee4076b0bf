// Correspondence: the template over a scan's 48 landmarks, subdivided step by step and
// projected onto the scan after each step. The result has the same vertex count and order
// for every scan (9648 vertices, 18944 triangles with the default steps llLL).
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/stats.h"
#include "landmarks/facerig48.h"

namespace facerig::geometry {
class MeshQuery;
}

namespace facerig::correspond {

struct CorrespondOptions {
  std::string steps = "llLL";  // l linear, L Loop (conventions.md)
  // A ray may travel this many local edge lengths to reach the scan.
  double reach = 0.75;
  // Hits whose scan normal turns more than this from the template normal are on the wrong
  // sheet (the side of the nose, the other lip): cos of the largest angle allowed.
  double min_normal_cos = 0.2;
  // How correspond_subject corresponds a subject's expressions: "track" deforms the person's
  // corresponded neutral onto each of them (track.h: the skin followed between the landmarks,
  // holes bridged smoothly), "project" corresponds every scan on its own as above (the paper).
  std::string method = "track";
  // Closed lips: the inner-lip landmarks first moved into the crease between the lips
  // (lip_seam.h), so the mouth opening starts where the skin parts. Off = landmarks as given.
  bool lip_seam = true;
};

struct StepReport {
  char kind = 'l';
  int vertices = 0, triangles = 0;
  int projected = 0;    // moved onto the scan along the normal
  int fallback = 0;     // no good ray hit; placed at the closest scan point within reach
  int missed = 0;       // nothing within reach (a hole, the scan's edge): left on the smooth surface
  int wrong_sheet = 0;  // ray hits refused because the scan faced the other way
  int flipped = 0;      // triangles whose normal turned over against the subdivided surface
  int flipped_before_repair = 0;  // the same before relaxing their vertices
  double subdivide_ms = 0, project_ms = 0;
};

/// Distance of the result's vertices to the scan surface.
using Residual = Summary;

struct CorrespondResult {
  Mesh mesh;                      // V #V by 3 on the scan, F template topology, TC per vertex
  std::vector<int> lips_into_seam;  // inner-lip landmark ids moved into the crease (lip_seam)
  std::vector<StepReport> steps;  // one per subdivision step
  Residual residual;
  double landmark_residual_max = 0;  // distance of vertices 0..47 from the given landmarks
  double bvh_ms = 0, residual_ms = 0, total_ms = 0;
  std::vector<std::string> warnings;
};

/// Corresponds one scan. `scan` passed validate_mesh; `landmarks` lie on it (checked here:
/// throws facerig::Error naming the points farther than 0.05 h). `source` names the scan
/// in messages.
CorrespondResult correspond(const Mesh& scan, const landmarks::Landmarks& landmarks,
                            const CorrespondOptions& options, const std::string& source);

/// The same, reusing a prebuilt query of the scan (for benchmarks and batch runs).
CorrespondResult correspond(const Mesh& scan, const geometry::MeshQuery& scan_query,
                            const landmarks::Landmarks& landmarks, const CorrespondOptions& options,
                            const std::string& source);

/// Unit normals of the scan's triangles (#F by 3), turned to face the way the face its
/// landmarks mark looks: a scan's triangles may wind either way.
Eigen::MatrixXd scan_face_normals(const Mesh& scan, const geometry::MeshQuery& scan_query,
                                  const landmarks::Landmarks& landmarks);

}  // namespace facerig::correspond
