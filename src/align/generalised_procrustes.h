// Generalised Procrustes analysis: several shapes with corresponding rows aligned to their
// common mean (for average faces and the average expression base).
#pragma once
#include <Eigen/Core>
#include <vector>

#include "align/rigid.h"

namespace facerig::align {

struct GeneralisedProcrustes {
  Eigen::MatrixXd mean;                  // #V by 3, in the first shape's frame
  std::vector<RigidTransform> transforms; // one per shape: shape -> mean
  int rounds = 0;
};

/// Aligns every shape (each #V by 3, corresponding rows) to the mean of the aligned shapes,
/// re-estimating the mean until it stops changing: rotation and translation, and with
/// `with_scale` a uniform scale too (the mean then keeps the shapes' average centroid size).
/// The mean is finally put in the first shape's frame (rigidly), so averaging one shape
/// returns it. Throws when the shapes differ in size or there are none.
GeneralisedProcrustes generalised_procrustes(const std::vector<Eigen::MatrixXd>& shapes, bool with_scale,
                                             int max_rounds = 30);

/// sqrt(mean squared distance of the rows from their centroid).
double centroid_size(const Eigen::MatrixXd& V);

}  // namespace facerig::align
