// Where a face is rigid: the weights that let alignment follow the head, not the expression.
#pragma once
#include <Eigen/Core>

namespace facerig::align {

/// Per-vertex weights of a template-topology mesh for rigid alignment: 1 at the vertices
/// nearest (of the 48 landmark vertices) the nose bridge, eye corners, temples, nose tip and
/// forehead, which expressions move least; `elsewhere` at the others.
///
/// Inputs:
///   V  #V by 3 positions, template topology (rows 0..47 the landmark vertices)
///   elsewhere  weight of the vertices outside the stable region
/// Returns #V weights.
Eigen::VectorXd stable_region_weights(const Eigen::MatrixXd& V, double elsewhere = 0.02);

}  // namespace facerig::align
