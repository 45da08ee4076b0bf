// facerig reconstruct: a face from one photo and its 2D landmarks.
#include "app/verbs.h"

#include <algorithm>
#include <cstdio>

#include "app/inputs.h"
#include "app/output.h"
#include "core/error.h"
#include "core/image.h"
#include "io/mesh_io.h"
#include "landmarks/pts.h"
#include "reconstruct/reconstruct.h"

namespace facerig::app {
namespace fs = std::filesystem;

int run_reconstruct(const ReconstructArgs& a) {
  reconstruct::ReconstructOptions o;
  if (a.camera == "orthographic") o.fit.camera = reconstruct::Camera::Kind::orthographic;
  else if (a.camera == "perspective") o.fit.camera = reconstruct::Camera::Kind::perspective;
  else throw Error("reconstruct: --camera is orthographic or perspective, not '" + a.camera + "'");
  if (o.fit.camera == reconstruct::Camera::Kind::perspective && !(a.focal > 0))
    throw Error("reconstruct: --camera perspective needs --focal PIXELS");
  if (!(a.sigma > 0)) throw Error("reconstruct: --sigma must be positive");
  if (a.texture_size < 16 || a.texture_size > 8192) throw Error("reconstruct: --texture-size must be 16..8192");
  o.fit.focal = a.focal;
  o.fit.sigma = a.sigma;
  o.fit.estimate_sigma = !a.sigma_given;
  o.fit.expressions = !a.no_expressions;
  if (!(a.expression_sigma > 0)) throw Error("reconstruct: --expression-sigma must be positive");
  o.fit.expression_sigma = a.expression_sigma;
  if (a.robust < 0) throw Error("reconstruct: --robust must be 0 (off) or positive");
  o.fit.robust_c = a.robust;
  o.neutral = a.neutral;
  o.fit.contour_sigma_factor = a.contour_sigma;
  o.fit.jaw_slide = a.jaw_slide;
  o.fit.feature_offsets = a.feature_offsets;
  o.fit.max_modes = a.max_modes;
  o.texture_size = a.texture_size;
  const landmarks::Points2D pts = landmarks::read_pts(a.landmarks);
  const Image photo = read_image(a.photo);
  const reconstruct::FaceModel model = read_template_model(a.model);
  const reconstruct::Reconstruction r = reconstruct::reconstruct(model, photo, pts, o, a.photo.string());
  Written written{io::write_mesh(a.out, r.face)};
  const Eigen::VectorXd e = r.fit.errors();
  std::printf("fitted %zu landmarks with %lld modes: reprojection %.2f px mean, %.2f px max; yaw %.1f, pitch %.1f, roll %.1f deg\n",
              r.fit.ibug.size(), static_cast<long long>(r.fit.coefficients.size()), e.mean(), e.maxCoeff(),
              r.fit.camera.yaw_pitch_roll().x(), r.fit.camera.yaw_pitch_roll().y(), r.fit.camera.yaw_pitch_roll().z());
  std::printf("shape %.2f from the mean (the model's 99 %% region: %.2f); landmark noise %.2f px assumed, %.2f measured\n",
              r.fit.coefficients.norm(), r.fit.coefficient_norm_p99, r.fit.sigma_px, r.fit.noise_px);
  if (r.fit.expression_weights.size() > 0) {
    std::vector<std::pair<double, std::string>> top;
    for (Eigen::Index k = 0; k < r.fit.expression_weights.size(); ++k)
      if (r.fit.expression_weights[k] >= 0.05) top.emplace_back(r.fit.expression_weights[k], r.fit.expression_names[std::size_t(k)]);
    std::sort(top.rbegin(), top.rend());
    std::string list;
    for (std::size_t k = 0; k < std::min<std::size_t>(top.size(), 5); ++k)
      list += (k ? ", " : "") + top[k].second + " " + std::to_string(top[k].first).substr(0, 4);
    std::printf("expressions: %s%s\n", top.empty() ? "none (all under 0.05)" : list.c_str(), a.neutral ? " (removed: --neutral)" : "");
  }
  std::printf("texture: %.0f %% from the photo, %.0f %% mirrored, %.0f %% from the mean; fit %.1f ms, texture %.0f ms\n",
              100 * r.texture.seen, 100 * r.texture.mirrored, 100 * r.texture.filled, r.fit.ms, r.texture_ms);
  if (!a.report.empty()) {
    auto j = reconstruction_report(r);
    j["photo"] = a.photo.string();
    j["landmarks_file"] = a.landmarks.string();
    j["model"] = a.model.string();
    written.report(a.report, j);
  }
  return written.print();
}


}  // namespace facerig::app
