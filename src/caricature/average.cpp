#include "caricature/average.h"

#include <Eigen/SVD>
#include <cmath>

#include "align/generalised_procrustes.h"
#include "caricature/bake.h"
#include "core/error.h"

namespace facerig::caricature {

FaceAverage average_faces(const std::vector<Mesh>& faces, const std::vector<std::string>& names,
                          const AverageOptions& o) {
  if (faces.empty()) throw Error("average: no faces given");
  if (names.size() != faces.size()) throw Error("average: one name per face is needed");
  const Mesh& first = faces.front();
  std::vector<Eigen::MatrixXd> P;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const Mesh& m = faces[i];
    if (m.V.rows() != first.V.rows() || m.F.rows() != first.F.rows() || m.F != first.F)
      throw Error("average: " + names[i] + " (" + std::to_string(m.V.rows()) + " vertices, " +
                  std::to_string(m.F.rows()) + " triangles) does not share the topology of " + names.front() + " (" +
                  std::to_string(first.V.rows()) + ", " + std::to_string(first.F.rows()) +
                  "): faces must be in template correspondence (facerig correspond)");
    P.push_back(m.V * (m.units.empty() ? 1.0 : metres_per_unit(m.units) * 1000.0));
  }
  const auto gpa = align::generalised_procrustes(P, o.with_scale);
  FaceAverage out;
  out.mesh.V = gpa.mean;
  out.mesh.F = first.F;
  out.mesh.units = "mm";

  // Principal components of the aligned faces about the mean (thin SVD of #faces by 3#V).
  const Eigen::Index n = gpa.mean.rows(), k = Eigen::Index(faces.size());
  Eigen::MatrixXd X(k, 3 * n);
  for (Eigen::Index i = 0; i < k; ++i) {
    const Eigen::MatrixXd d = gpa.transforms[std::size_t(i)].apply(P[std::size_t(i)]) - gpa.mean;
    for (Eigen::Index v = 0; v < n; ++v) X.block(i, 3 * v, 1, 3) = d.row(v);
  }
  if (k > 1) {
    const Eigen::BDCSVD<Eigen::MatrixXd> svd(X, Eigen::ComputeThinV);
    const Eigen::Index modes = std::min<Eigen::Index>({k - 1, o.max_modes, svd.singularValues().size()});
    for (Eigen::Index m = 0; m < modes; ++m) {
      const double sd = svd.singularValues()[m] / std::sqrt(double(k - 1));
      if (!(sd > 1e-9)) break;
      MorphTarget t;
      t.name = "pc" + std::to_string(m + 1);
      t.D.resize(n, 3);
      for (Eigen::Index v = 0; v < n; ++v) t.D.row(v) = sd * svd.matrixV().block(3 * v, m, 3, 1).transpose();
      out.mesh.targets.push_back(std::move(t));
      out.deviations.push_back(sd / std::sqrt(double(n)));
    }
  }

  // The mean texture: every textured face baked into one frontal layout, averaged per texel.
  const Eigen::MatrixXd uv = frontal_uv(gpa.mean);
  const int S = o.texture_size;
  std::vector<double> sum(std::size_t(S) * std::size_t(S) * 3, 0.0);
  std::vector<int> count(std::size_t(S) * std::size_t(S), 0);
  int textured = 0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    nlohmann::ordered_json j = {{"scale", gpa.transforms[i].scale},
                                {"rotation_deg", gpa.transforms[i].rotation_degrees()},
                                {"rms_to_mean_mm", std::sqrt((gpa.transforms[i].apply(P[i]) - gpa.mean).rowwise().squaredNorm().mean())},
                                {"texture", !faces[i].texture.empty() && faces[i].has_uv()}};
    out.report["faces"][names[i]] = j;
    if (faces[i].texture.empty() || !faces[i].has_uv()) continue;
    const BakedTexture b = bake_texture(faces[i], uv, S, S);
    for (std::size_t t = 0; t < count.size(); ++t)
      if (b.covered[t]) {
        ++count[t];
        for (int c = 0; c < 3; ++c) sum[t * 3 + std::size_t(c)] += b.image.pixels[t * 3 + std::size_t(c)];
      }
    ++textured;
  }
  if (textured > 0) {
    Image& tex = out.mesh.texture;
    tex.width = tex.height = S;
    tex.channels = 3;
    tex.pixels.assign(std::size_t(S) * std::size_t(S) * 3, 0);
    for (std::size_t t = 0; t < count.size(); ++t)
      for (int c = 0; c < 3; ++c)
        tex.pixels[t * 3 + std::size_t(c)] =
            std::uint8_t(count[t] ? std::lround(sum[t * 3 + std::size_t(c)] / count[t]) : 128);
    out.mesh.TC = uv;
    out.mesh.FTC = out.mesh.F;
  } else if ([&] {
               for (const auto& f : faces)
                 if (f.VC.rows() != f.V.rows()) return false;
               return true;
             }()) {
    out.mesh.VC = Eigen::MatrixXd::Zero(n, 3);
    for (const auto& f : faces) out.mesh.VC += f.VC / double(faces.size());
  }
  out.report["faces_averaged"] = faces.size();
  out.report["with_scale"] = o.with_scale;
  out.report["textured_faces"] = textured;
  out.report["procrustes_rounds"] = gpa.rounds;
  out.report["principal_components"] = out.deviations;
  return out;
}

}  // namespace facerig::caricature
