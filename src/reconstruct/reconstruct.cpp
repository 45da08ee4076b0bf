#include "reconstruct/reconstruct.h"

#include <chrono>
#include <cmath>

#include "core/error.h"
#include "landmarks/ibug68.h"

namespace facerig::reconstruct {

Reconstruction reconstruct(const FaceModel& model, const Image& photo, const landmarks::Points2D& points,
                           const ReconstructOptions& o, const std::string& source) {
  if (photo.empty()) throw Error(source + ": the image is empty");
  Reconstruction r;
  r.fit = fit_to_landmarks(model, points, photo.width, photo.height, o.fit, source);
  r.face.V = r.fit.V;
  r.face.F = model.mean.F;
  r.face.units = model.mean.units.empty() ? "mm" : model.mean.units;
  if (o.texture) {
    const auto t0 = std::chrono::steady_clock::now();
    const FaceFrame frame = face_frame(model.mean.V, model.mean.F, model.ibug68);
    r.texture = texture_from_photo(r.face, r.fit.camera, photo, frame, &model.mean, o.texture_size);
    r.face.TC = r.texture.uv;
    r.face.FTC = r.face.F;
    r.face.texture = r.texture.image;
    r.face.texture_name = "photo_texture.png";
    r.texture_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  if (o.neutral) r.face.V = r.fit.V_neutral;  // the same skin points, so the texture still fits
  return r;
}

nlohmann::ordered_json reconstruction_report(const Reconstruction& r) {
  const FitResult& f = r.fit;
  const Camera& c = f.camera;
  nlohmann::ordered_json j;
  const Eigen::VectorXd e = f.errors();
  nlohmann::ordered_json per = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < f.ibug.size(); ++i)
    per.push_back({{"ibug", f.ibug[i]},
                   {"observed_px", {f.observed(Eigen::Index(i), 0) + 0.5, f.observed(Eigen::Index(i), 1) + 0.5}},
                   {"fitted_px", {f.projected(Eigen::Index(i), 0) + 0.5, f.projected(Eigen::Index(i), 1) + 0.5}},
                   {"error_px", e[Eigen::Index(i)]},
                   {"contour_vertex", f.contour_vertex[i] < 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(f.contour_vertex[i])}});
  const Eigen::Vector3d ypr = c.yaw_pitch_roll();
  j["reprojection_px"] = {{"mean", e.mean()}, {"max", e.maxCoeff()}, {"rms", std::sqrt(e.squaredNorm() / double(e.size()))}};
  j["camera"] = {{"model", c.kind == Camera::Kind::orthographic ? "scaled orthographic" : "perspective"},
                 {"R", {{c.R(0, 0), c.R(0, 1), c.R(0, 2)}, {c.R(1, 0), c.R(1, 1), c.R(1, 2)}, {c.R(2, 0), c.R(2, 1), c.R(2, 2)}}},
                 {"t", {c.t.x(), c.t.y(), c.t.z()}},
                 {"scale_px_per_unit", c.scale},
                 {"focal_px", c.focal},
                 {"cx", c.cx},
                 {"cy", c.cy},
                 {"yaw_deg", ypr.x()},
                 {"pitch_deg", ypr.y()},
                 {"roll_deg", ypr.z()},
                 {"convention", "pixels 0-based continuous (top-left pixel centre 0.5, 0.5), v down; camera looks along -z, y up; p = R X + t"}};
  j["coefficients"] = std::vector<double>(f.coefficients.data(), f.coefficients.data() + f.coefficients.size());
  j["coefficient_norm"] = f.coefficients.norm();
  j["coefficient_norm_p99"] = f.coefficient_norm_p99;
  j["plausible"] = f.coefficients.norm() <= f.coefficient_norm_p99;
  nlohmann::ordered_json ex = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < f.expression_names.size(); ++k) ex[f.expression_names[k]] = f.expression_weights[Eigen::Index(k)];
  j["expressions"] = ex;
  j["sigma_px"] = f.sigma_px;
  j["noise_px"] = f.noise_px;
  j["passes"] = f.passes;
  if (f.feature_offset_tau > 0) {
    // FitOptions::feature_offsets: each feature's shift from the model's points, in the face's units.
    nlohmann::ordered_json off = nlohmann::ordered_json::object();
    for (Eigen::Index g = 0; g < f.feature_offsets.rows(); ++g)
      off[landmarks::ibug::kFeatureNames[std::size_t(g)]] = {f.feature_offsets(g, 0), f.feature_offsets(g, 1), f.feature_offsets(g, 2)};
    j["feature_offsets"] = {{"tau_h", f.feature_offset_tau}, {"units", r.face.units}, {"offsets", off}};
  }
  j["texture"] = {{"seen", r.texture.seen}, {"mirrored", r.texture.mirrored}, {"filled", r.texture.filled}};
  j["fit_ms"] = f.ms;
  j["texture_ms"] = r.texture_ms;
  j["landmarks"] = per;
  return j;
}

}  // namespace facerig::reconstruct
