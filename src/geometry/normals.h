// Normals of a triangle mesh, one function each (libigl's per_face_normals and
// per_vertex_normals).
#pragma once
#include <Eigen/Core>

#include "core/mesh.h"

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

}  // namespace facerig::geometry
