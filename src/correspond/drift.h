// Correspondence drift against ground truth: how far vertex i of an expression lies from
// where the ground truth says the skin point of neutral vertex i went.
#pragma once
#include <Eigen/Core>

#include "core/mesh.h"
#include "core/stats.h"

namespace facerig::correspond {

struct DriftStats : Summary {
  int vertices = 0;  // vertices scored (those within `max_gt_distance` of the neutral truth)
};

/// result_neutral, result_expr: #V by 3 corresponded vertices (same ids). gt_neutral and
/// gt_expr: ground-truth meshes sharing one vertex order (a vertex id = a skin point).
/// Each neutral result vertex is located on gt_neutral (closest point: triangle +
/// barycentric); the same barycentric point of gt_expr is where vertex i should be.
DriftStats correspondence_drift(const Eigen::MatrixXd& result_neutral, const Eigen::MatrixXd& result_expr,
                                const Mesh& gt_neutral, const Mesh& gt_expr, double max_gt_distance = 1.0);

}  // namespace facerig::correspond
