// The head's rigid motion between two captures of a person: the face's stable region (its
// corresponded vertices) together with the skin the scans see over the skull, away from the
// face (the crown, the back of the head, the ears), which no expression moves.
//
// Why both: expressions move the face's "stable" region too (raised brows drag the forehead and
// temples), so the face alone left 1.2-1.7 mm of motion error in fear and surprise on sim-dev's
// ICT people (1.10 mm mean over its 27 shapes; 0.86 with the skull's skin at weight 30, 0.79 at
// 150, where ICT's joys, whose truth moves the skull itself, lose 0.2-0.6 mm). The skull's skin
// alone is nearly a sphere: its information has two strong directions and four weak ones (a
// turn about the head's centre slides it over itself), so the face decides those.
// Measured in docs/correspondence.md (rig table). h below is landmarks::face_size (nose bridge
// to chin), in the meshes' units.
#pragma once
#include <Eigen/Core>

#include "align/rigid.h"
#include "core/mesh.h"

namespace facerig::geometry {
class MeshQuery;
}

namespace facerig::align {

struct HeadMotionOptions {
  double away_from_face = 0.18;  // × h: a neutral scan point this far from every face vertex is over the skull
  int min_points = 300;          // fewer such points (a scan of the face alone): the face's stable region only
  int max_points = 4000;         // the skull points used, an even subsample of those found
  double skull_weight = 150;     // a skull point's point-to-plane weight against a face vertex's (face weights 1)
  double reach = 0.045;          // × h: a skull point matches scan skin no farther than this
  double min_sigma = 0.0025;     // × h: floor of the robust scale of the skull residuals
  int max_iterations = 30;
};

/// What a person's neutral capture gives every other capture's head motion.
struct HeadReference {
  Eigen::MatrixXd face;    // #V by 3 the corresponded neutral, template topology
  Eigen::VectorXd prior;   // #V stable-region weights (stable_region_weights)
  Eigen::MatrixXd skull;   // #S by 3 neutral scan points over the skull (empty when under min_points)
  double skull_scale = 1;  // weight of each kept skull point, so a subsample weighs what all would
  double h = 0;            // face size (landmarks::face_size), the unit of the options
  int skull_found = 0;     // skull points found before the subsample
};

/// The reference without skull points: the stable-region weights and the face size of the
/// neutral corresponded `face` (#V by 3, template topology), for captures with no scan (a
/// registered set) or a scan of the face alone.
HeadReference face_reference(const Eigen::MatrixXd& face);

/// Inputs:
///   face  #V by 3 the neutral corresponded (template topology: rows 0..47 the landmarks)
///   neutral_scan  the neutral's scan in the same frame (its border vertices are never used)
/// The skull points: scan vertices off its border, farther than away_from_face · h from every
/// face vertex and above the mouth (along mouth corners → outer eye corners; the neck and
/// shoulders below move apart from the skull).
HeadReference head_reference(const Eigen::MatrixXd& face, const Mesh& neutral_scan,
                             const HeadMotionOptions& options = {});

struct HeadMotion {
  RigidTransform T;       // moves the neutral onto the capture: x_k = R x_0 + t
  double face_rms = 0;    // weighted RMS of the stable region after the fit
  int skull_points = 0;   // skull points matched in the last round (0: the face alone)
  double skull_rms = 0;   // their point-to-plane RMS
  int iterations = 0;     // Gauss-Newton rounds of the joint fit
  double ms = 0;          // time of the whole estimate
};

/// The rigid motion from the neutral to a capture by the face alone: robust Procrustes of the
/// stable region (robust_procrustes with ref.prior, min sigma 0.002 h). `face` #V by 3 the
/// capture corresponded (same topology as ref.face).
HeadMotion stable_region_motion(const HeadReference& ref, const Eigen::MatrixXd& face);

/// The rigid motion from the neutral to a capture: stable_region_motion, then, when the reference has skull points, a joint
/// Gauss-Newton fit of that region's weighted point-to-point terms and the skull points'
/// point-to-plane distances to the capture's scan (closest points within reach, off the scan's
/// border; Geman-McClure weights, sigma = max(min_sigma h, 1.4826 median)).
///
/// Inputs:
///   ref  from head_reference
///   face  #V by 3 the capture corresponded (same topology as ref.face)
///   scan  the capture's scan
HeadMotion head_motion(const HeadReference& ref, const Eigen::MatrixXd& face, const geometry::MeshQuery& scan,
                       const HeadMotionOptions& options = {});

}  // namespace facerig::align
