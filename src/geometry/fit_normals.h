// A mesh moved along its normals until its shading matches given normals: each edge (i, j)
// is asked to lie in the tangent plane of the mean of the two target normals, each vertex
// moving only along its target normal by a height h_i:
//     h = argmin  sum_(i,j) ((x_j - x_i + h_j t_j - h_i t_i) . m_ij)^2  +  mu sum_i (h_i / l)^2
// (m_ij = normalised t_i + t_j, l the mean edge length), a sparse linear least-squares problem
// solved once by a Cholesky factorisation. The shape-from-normals step of normal-guided mesh
// smoothing (Sun et al., "Fast and Effective Feature-Preserving Mesh Denoising", TVCG 2007,
// its vertex update), here with a target normal field rather than a filtered one.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace facerig::geometry {

/// Inputs:
///   V       #V by 3 positions
///   F       #F by 3 triangles
///   T       #V by 3 unit target normals (rows of zeros: vertices kept where they are)
///   mu      weight of staying put, relative to the edges' fit
/// Returns #V by 3 positions V + h T.
Eigen::MatrixXd fit_normals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& T, double mu = 0.01);

}  // namespace facerig::geometry
