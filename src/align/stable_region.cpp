#include "align/stable_region.h"

#include <algorithm>
#include <vector>

#include "landmarks/facerig48.h"
#include "template/template.h"

namespace facerig::align {

Eigen::VectorXd stable_region_weights(const Eigen::MatrixXd& V, double elsewhere) {
  std::vector<int> stable;
  // Over bone: nasal bridge, eye corners, temples, nose tip and the forehead (frontal bone).
  // The forehead moves when brows rise, but adding it still lowered the motion error on
  // sim-dev (1.08 to 1.01 mm mean over 18 scans, tools/eval-rig-sim-dev.sh); the robust
  // weights drop what a raised brow drags along.
  for (const char* l : {"nose_bridge", "eye_inner_r", "eye_inner_l", "eye_outer_r", "eye_outer_l", "temple_r",
                        "temple_l", "nose_tip", "forehead_l", "forehead_c", "forehead_r"})
    stable.push_back(landmarks::index_of(l));
  Eigen::VectorXd w = Eigen::VectorXd::Constant(V.rows(), elsewhere);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    Eigen::Index best = 0;
    (V.topRows(face_template::kLandmarkVertices).rowwise() - V.row(i)).rowwise().squaredNorm().minCoeff(&best);
    if (std::find(stable.begin(), stable.end(), int(best)) != stable.end()) w[i] = 1;
  }
  return w;
}

}  // namespace facerig::align
