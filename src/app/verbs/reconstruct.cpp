// facerig reconstruct: a face from one photo and its 2D landmarks.
#include "app/verbs.h"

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
  o.fit.contour_sigma_factor = a.contour_sigma;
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
