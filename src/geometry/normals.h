// Normals of a triangle mesh, one function each (libigl's per_face_normals and
// per_vertex_normals), and the smooth-shaded normal at points on it.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/mesh.h"
#include "geometry/mesh_query.h"

namespace facerig::geometry {

/// Unit normals of the triangles, (b - a) x (c - a) for corners a, b, c: counter-clockwise
/// seen from the side the normal points to.
///
/// Inputs:
///   V  #V by 3 positions
///   F  #F by 3 vertex ids
/// Returns #F by 3 unit normals; zero rows for degenerate triangles.
Eigen::MatrixXd face_normals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// Unit area-weighted vertex normals, #V by 3 (zero for unused vertices): core/mesh.h's,
/// the one implementation (io writes it into every GLB).
using facerig::vertex_normals;

/// The normals a smooth-shaded mesh shows at points on it: sum_a b_a N(F(face, a)), normalised.
///
/// Inputs:
///   at  #P located points (a triangle of F and barycentric weights each)
///   F   #F by 3 vertex ids
///   N   #V by 3 unit vertex normals
/// Returns #P by 3 unit vectors (zero rows where the blend vanishes).
Eigen::MatrixXd interpolated_normals(const std::vector<SurfacePoint>& at, const Eigen::MatrixXi& F, const Eigen::MatrixXd& N);

}  // namespace facerig::geometry
