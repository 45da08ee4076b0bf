// A mouth interior for faces in template topology: a dark pocket behind the mouth opening,
// so that an open mouth shows a mouth and not the background through the template's hole.
// The template is an annulus (landmarks-48.md): its inner border is the inner lip line,
// through landmarks 14..21. Scanners do not capture teeth or tongue; the pocket only has to
// read as the inside of a mouth, as the dark "mouth bag" of game and film face rigs does.
//
// Every pocket vertex is a fixed blend of the lip line's vertices plus a fixed offset into
// the head, so it follows each shape, animation and caricature of the face:
//   C = B * V(loop, :) + D
// computed once per face (mouth_interior) and applied to any pose (place_mouth_interior).
#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/mesh.h"

namespace facerig::rig {

struct MouthInterior {
  std::vector<int> loop;  // #L vertex ids of the mouth opening's border, in order
  Eigen::MatrixXd B;      // #C by #L blend weights, each row summing to 1 (first #L rows: the loop itself)
  Eigen::MatrixXd D;      // #C by 3 offsets into the head at the neutral, in the face's units
  Eigen::MatrixXi F;      // #T by 3 triangles over the #C pocket vertices, facing out of the mouth
  Eigen::RowVector3d colour{0.10, 0.03, 0.03};  // dark red-brown, linear RGB in [0, 1]
};

/// Whether `face` has the template's mouth opening: a border loop through vertex 14
/// (mouth_corner_r) that holds the other seven mouth landmarks 15..21 too. A scan almost
/// never does; every face in template topology does.
bool has_mouth_opening(const Mesh& face);

/// The pocket for a face in template topology. `neutral.V` #V by 3 (first 48 vertices the
/// landmarks); `rings` rings of vertices between the lip line and the pocket's back;
/// `depth` its depth as a fraction of the mouth's width. Throws when vertex 14
/// (mouth_corner_r) is on no border loop (not template topology).
MouthInterior mouth_interior(const Mesh& neutral, int rings = 4, double depth = 0.5);

/// The pocket's vertices for the face's vertices V (#V by 3, any pose of the same face):
/// #C by 3.
Eigen::MatrixXd place_mouth_interior(const MouthInterior& mouth, const Eigen::MatrixXd& V);

}  // namespace facerig::rig
