// Point-to-plane ICP for meshes without correspondence (a new person's raw neutral scan
// against a rig's neutral, for transfer).
#pragma once
#include <Eigen/Core>

#include "align/rigid.h"

namespace facerig::align {

struct IcpOptions {
  int max_iterations = 40;
  double max_pair_distance = 10;  // pairs farther apart are ignored (in the meshes' units)
  double trim_fraction = 0.1;     // the worst fraction of pairs is ignored each round
  double tolerance = 1e-7;        // stop when the update rotates/moves less than this
};

struct IcpResult {
  RigidTransform T;   // moves source onto target
  double rms = 0;     // point-to-plane RMS of the pairs used in the last round
  int iterations = 0;
  int pairs = 0;      // pairs used in the last round
};

/// Aligns `source` points (#S by 3) to the target surface given by points `target` (#T by 3)
/// with unit normals `target_normals` (#T by 3), starting from `initial`. Pairs are nearest
/// target points (nanoflann kd-tree); each round solves the linearised point-to-plane problem
/// (small rotation + translation, 6 by 6 normal equations).
IcpResult icp_point_to_plane(const Eigen::MatrixXd& source, const Eigen::MatrixXd& target,
                             const Eigen::MatrixXd& target_normals, const RigidTransform& initial = {},
                             const IcpOptions& options = {});

}  // namespace facerig::align
