// Even spacing of a mesh's vertices over the surface they lie on, keeping the surface:
// tangential relaxation, the smoothing step of isotropic remeshing (Botsch & Kobbelt, "A
// Remeshing Approach to Multiresolution Modeling", SGP 2004). Vertices laid on a surface by
// projection inherit the projection's uneven spacing, and the area-weighted normals of
// uneven triangles wobble: ripples in the shading of a surface that is itself smooth.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "geometry/mesh_query.h"

namespace facerig::geometry {

/// Moves every free vertex `step` of the way towards its one-ring's centroid within its tangent
/// plane, then back onto `surface` (its closest point), `iterations` times.
///
/// Inputs:
///   V           #V by 3 positions on (or near) `surface`
///   F           #F by 3 the mesh's triangles
///   surface     the surface the vertices stay on
///   pinned      #V: vertices that keep their place (landmarks, borders, points off the surface)
///   iterations  rounds of relaxation
///   step        share of the way to the centroid per round, (0, 1]
/// Returns #V located points on `surface` (pinned vertices: their own closest point).
std::vector<SurfacePoint> relax_on_surface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const MeshQuery& surface,
                                           const std::vector<bool>& pinned, int iterations = 10, double step = 0.5);

}  // namespace facerig::geometry
