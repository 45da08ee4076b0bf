// Which triangles of a surface a scanner in front of it would see: the outer skin of a face
// mesh without the cavities a modelled head holds (ICT-FaceKit's nostrils run up into the
// nose, its eyelids turn in behind the lid margin).
#pragma once
#include <Eigen/Core>
#include <vector>

namespace facerig::geometry {

class MeshQuery;

/// Inputs:
///   surface  query of the mesh (V #V by 3, F #F by 3, triangles wound counter-clockwise seen
///            from outside)
///   views    unit directions from the surface towards cameras at infinity
///   min_cos  a triangle seen at a grazing angle (its normal's cosine with the view below this)
///            does not count as seen from that view
/// Returns #F flags: true where the triangle's centre, lifted off it by a ten-thousandth of the
/// mesh's size, faces at least one view and the ray from it towards that view leaves the mesh
/// without a hit.
std::vector<bool> visible_faces(const MeshQuery& surface, const std::vector<Eigen::Vector3d>& views, double min_cos = 0.1);

/// Views of a face as a scanner's cameras see it: the face frame's out axis (rows of `axes`:
/// x to the subject's left, y up, z out of the face; landmarks::face_axes) turned by every
/// yaw in `yaw_deg` about y and every pitch in `pitch_deg` about x.
std::vector<Eigen::Vector3d> scanner_views(const Eigen::Matrix3d& axes, const std::vector<double>& yaw_deg,
                                           const std::vector<double>& pitch_deg);

}  // namespace facerig::geometry
