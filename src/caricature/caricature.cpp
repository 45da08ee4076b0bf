#include "caricature/caricature.h"

#include <cmath>

#include "core/error.h"
#include "geometry/smooth_field.h"

namespace facerig::caricature {

namespace {

void check_same_count(const Mesh& face, const Mesh& average) {
  if (face.V.rows() != average.V.rows())
    throw Error("caricature: the face has " + std::to_string(face.V.rows()) + " vertices, the average " +
                std::to_string(average.V.rows()) + ": both must be in template correspondence");
}

}  // namespace

Eigen::MatrixXd average_in_face_frame(const Mesh& face, const Mesh& average, bool with_scale) {
  check_same_count(face, average);
  const double to_mm = face.units.empty() ? 1.0 : metres_per_unit(face.units) * 1000.0;
  const double avg_mm = average.units.empty() ? 1.0 : metres_per_unit(average.units) * 1000.0;
  const Eigen::MatrixXd P = face.V * to_mm, A = average.V * avg_mm;
  const align::RigidTransform T = align::weighted_procrustes(P, A, {}, with_scale);  // face -> average
  return T.inverse().apply(A) / to_mm;
}

Eigen::MatrixXd caricature_direction(const Mesh& face, const Mesh& average, const CaricatureOptions& o) {
  const Eigen::MatrixXd d = face.V - average_in_face_frame(face, average, o.with_scale);
  if (!(o.smooth > 0)) return d;
  geometry::SmoothFieldData data;
  geometry::smooth_field_precomputation(face.F, face.V.rows(), o.smooth, data);
  return geometry::smooth_field(data, d);
}

Eigen::MatrixXd caricature(const Mesh& face, const Mesh& average, const CaricatureOptions& o) {
  check_same_count(face, average);
  if (!std::isfinite(o.factor) || o.factor < 0) throw Error("caricature: the factor must be a number of at least 0");
  if (!o.pca) return face.V + (o.factor - 1) * caricature_direction(face, average, o);
  const double to_mm = face.units.empty() ? 1.0 : metres_per_unit(face.units) * 1000.0;
  const double avg_mm = average.units.empty() ? 1.0 : metres_per_unit(average.units) * 1000.0;
  const Eigen::MatrixXd P = face.V * to_mm, A = average.V * avg_mm;
  const align::RigidTransform T = align::weighted_procrustes(P, A, {}, o.with_scale);  // face -> average
  const Eigen::MatrixXd Pa = T.apply(P);
  Eigen::MatrixXd out;
  {
    std::vector<const MorphTarget*> pcs;
    for (const auto& t : average.targets)
      if (t.name.rfind("pc", 0) == 0) pcs.push_back(&t);
    if (pcs.empty()) throw Error("caricature: the average has no principal components (pc1, pc2, ...) to exaggerate in");
    // Components are orthogonal directions of length s_i: coefficient = <d, D_i> / s_i^2.
    std::vector<double> s;
    for (const auto* t : pcs) s.push_back(std::sqrt((t->D * avg_mm).squaredNorm()));
    double mean_s = 0;
    for (double v : s) mean_s += v / double(s.size());
    const Eigen::MatrixXd d = Pa - A;
    Eigen::MatrixXd spanned = Eigen::MatrixXd::Zero(d.rows(), 3), pushed = spanned;
    for (std::size_t i = 0; i < pcs.size(); ++i) {
      if (!(s[i] > 0)) continue;
      const Eigen::MatrixXd Di = pcs[i]->D * avg_mm;
      const double c = (d.array() * Di.array()).sum() / (s[i] * s[i]);
      spanned += c * Di;
      pushed += c * (1 + (o.factor - 1) * mean_s / s[i]) * Di;
    }
    out = A + (d - spanned) + pushed;
  }
  return T.inverse().apply(out) / to_mm;
}

}  // namespace facerig::caricature
