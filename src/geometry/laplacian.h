// The uniform graph Laplacian of a triangle mesh (libigl's adjacency-based "uniform" weights):
// row i is x_i minus the mean of i's neighbours. It depends on the connectivity alone, so two
// meshes in one topology (every face in template correspondence) share it.
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace facerig::geometry {

/// Each vertex's neighbours, each once, sorted.
///
/// Inputs:
///   F  #F by 3 vertex ids
///   n_vertices  #V
/// Returns #V lists.
std::vector<std::vector<int>> unique_rings(const Eigen::MatrixXi& F, Eigen::Index n_vertices);

/// L  #V by #V, L(i,i) = 1 and L(i,j) = -1/|ring(i)| for each neighbour j (a vertex with no
/// neighbour has the row of the identity).
///
/// Inputs:
///   F  #F by 3 vertex ids
///   n_vertices  #V
Eigen::SparseMatrix<double> uniform_laplacian(const Eigen::MatrixXi& F, Eigen::Index n_vertices);

/// |(L D)_i| per vertex: how far each vertex's value is from its neighbours' mean (0 on a
/// constant field; crinkles raise it). With D a displacement field, its mean is the roughness
/// figure the transfer reports.
///
/// Inputs:
///   L  #V by #V from uniform_laplacian
///   D  #V by k values per vertex
/// Returns #V norms.
Eigen::VectorXd laplacian_norms(const Eigen::SparseMatrix<double>& L, const Eigen::MatrixXd& D);

}  // namespace facerig::geometry
