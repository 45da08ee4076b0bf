#include "align/generalised_procrustes.h"

#include <string>

#include "core/error.h"

namespace facerig::align {

double centroid_size(const Eigen::MatrixXd& V) {
  const Eigen::RowVector3d c = V.colwise().mean();  // evaluated once, not per row
  return std::sqrt((V.rowwise() - c).rowwise().squaredNorm().mean());
}

GeneralisedProcrustes generalised_procrustes(const std::vector<Eigen::MatrixXd>& shapes, bool with_scale,
                                             int max_rounds) {
  if (shapes.empty()) throw Error("procrustes: no shapes to average");
  const Eigen::Index n = shapes.front().rows();
  double size = 0;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    if (shapes[i].rows() != n || shapes[i].cols() != 3)
      throw Error("procrustes: shape " + std::to_string(i + 1) + " has " + std::to_string(shapes[i].rows()) +
                  " points, the first " + std::to_string(n));
    size += centroid_size(shapes[i]) / double(shapes.size());
  }
  GeneralisedProcrustes g;
  g.mean = shapes.front();
  g.transforms.resize(shapes.size());
  for (g.rounds = 1; g.rounds <= max_rounds; ++g.rounds) {
    Eigen::MatrixXd next = Eigen::MatrixXd::Zero(n, 3);
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      g.transforms[i] = weighted_procrustes(shapes[i], g.mean, {}, with_scale);
      next += g.transforms[i].apply(shapes[i]) / double(shapes.size());
    }
    if (with_scale) {  // without a fixed size the mean would shrink round by round
      const Eigen::RowVector3d c = next.colwise().mean();
      next = ((next.rowwise() - c) * (size / centroid_size(next))).rowwise() + c;
    }
    const double change = (next - g.mean).rowwise().norm().maxCoeff();
    g.mean = next;
    if (change < 1e-10 * size) break;
  }
  g.rounds = std::min(g.rounds, max_rounds);
  // Anchor the mean in the first shape's frame, then the final transforms onto it.
  g.mean = weighted_procrustes(g.mean, shapes.front()).apply(g.mean);
  for (std::size_t i = 0; i < shapes.size(); ++i) g.transforms[i] = weighted_procrustes(shapes[i], g.mean, {}, with_scale);
  return g;
}

}  // namespace facerig::align
