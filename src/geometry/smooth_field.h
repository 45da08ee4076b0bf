// Smoothing a field over a mesh (a displacement, a colour) without moving its smooth part:
// the least-squares filter X = argmin |X - D|^2 + mu |L X|^2, L the uniform Laplacian's rows of
// the interior vertices (implicit fairing in the spirit of Taubin 1995 and Desbrun et al. 1999;
// the squared Laplacian makes it a gentle low pass). On a regular mesh a wave of wavelength w
// edges keeps the factor 1 / (1 + mu lambda^2), lambda ~ (2 pi / w)^2 / 4: mu = 30 keeps 99.6 %
// of a 30-edge wave, 77 % of a 10-edge one and 8 % of a 4-edge one (the template's edges are
// about 2 mm). Border vertices have no row of their own (their one-sided ring would pull the
// field inwards), so a field whose every interior value is its ring's mean (a constant; on a
// regular grid a linear field) passes unchanged. It depends on connectivity alone: one
// precomputation serves every mesh in one topology. Precompute/solve pair, as libigl's
// arap_precomputation / arap_solve.
// (The squared Laplacian: as in the fairing of Kobbelt et al. 1998, "Interactive multi-resolution
// modeling on arbitrary meshes".)
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace facerig::geometry {

struct SmoothFieldData {
  double mu = 0;  // 0: the identity
  Eigen::SparseMatrix<double, Eigen::RowMajor> L, Lt;  // the interior rows of the uniform Laplacian, and L^T
};

/// Inputs:
///   F  #F by 3 vertex ids
///   n_vertices  #V
///   mu  strength >= 0 (dimensionless: the uniform Laplacian has no length in it)
/// Output:
///   data  the system (solved by conjugate gradients: cheaper here than a factorisation)
void smooth_field_precomputation(const Eigen::MatrixXi& F, Eigen::Index n_vertices, double mu, SmoothFieldData& data);

/// Inputs:
///   data  from smooth_field_precomputation
///   D  #V by k field
/// Returns #V by k, the smoothed field (D itself when mu = 0).
Eigen::MatrixXd smooth_field(const SmoothFieldData& data, const Eigen::MatrixXd& D);

}  // namespace facerig::geometry
