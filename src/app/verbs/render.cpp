// facerig render: a picture, a figure sheet or a video.
#include "app/verbs.h"

#include <algorithm>
#include <cstdio>
#include <optional>

#include "app/inputs.h"
#include "app/output.h"
#include "app/progress.h"
#include "core/error.h"
#include "core/text.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "landmarks/facerig48.h"
#include "render/canvas.h"
#include "render/renderer.h"
#include "render/sheet.h"
#include "render/video.h"
#include "rig/rig.h"

namespace facerig::app {
namespace fs = std::filesystem;

namespace {

// The mesh turned into the landmarks' frame and drawn from `view`, with each point as a dot
// (red; the compared set blue, joined to the first by a line). Dots are not depth-tested:
// from the side, points on the far side show through.
Image render_with_landmarks(render::Renderer& ren, const Mesh& mesh, const Eigen::MatrixXd& V, const fs::path& lm_path,
                            const fs::path& compare_path, render::View view) {
  const landmarks::Landmarks lm = landmarks::read_landmarks(lm_path);
  std::optional<landmarks::Landmarks> other;
  if (!compare_path.empty()) other = landmarks::read_landmarks(compare_path);
  const Eigen::Matrix3d R = landmarks::face_axes(lm);
  const Eigen::RowVector3d c = lm.P.colwise().mean();
  auto turn = [&](const Eigen::MatrixXd& P) -> Eigen::MatrixXd { return (P.rowwise() - c) * R.transpose(); };
  const Eigen::MatrixXd Vt = turn(V);
  Mesh turned = mesh;
  turned.V = Vt;
  ren.set_mesh(turned);
  // Frame the face the landmarks span (a scan may hold shoulders and hair), with room around it.
  const Eigen::MatrixXd L = turn(lm.P);
  Eigen::Matrix<double, 2, 3> box;
  const Eigen::RowVector3d lo = L.colwise().minCoeff(), hi = L.colwise().maxCoeff(), pad = 0.25 * (hi - lo);
  box.row(0) = lo - pad;
  box.row(1) = hi + pad;
  const render::Camera cam = render::frame_camera(box, view, double(ren.width()) / double(ren.height()));
  render::Segments lines;
  if (other) {
    lines.A = L;
    lines.B = turn(other->P);
    lines.colour = {0.1f, 0.2f, 0.9f};
  }
  Image im = ren.draw(cam, Vt, {}, other ? &lines : nullptr);
  const double dot = std::max(2.0, ren.height() / 160.0);
  auto draw_points = [&](const Eigen::MatrixXd& P, render::Rgb colour) {
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const Eigen::Vector4f clip = cam.projection * cam.view * Eigen::Vector4f(float(P(i, 0)), float(P(i, 1)), float(P(i, 2)), 1.f);
      if (clip.w() <= 0) continue;
      const double x = (double(clip.x() / clip.w()) + 1) / 2 * im.width, y = (1 - double(clip.y() / clip.w())) / 2 * im.height;
      render::fill_rect(im, int(x - dot), int(y - dot), int(2 * dot + 1), int(2 * dot + 1), colour);
    }
  };
  if (other) draw_points(turn(other->P), {30, 60, 230});
  draw_points(L, {230, 20, 20});
  return im;
}

}  // namespace

int run_render(const RenderArgs& a) {
  const render::View view = render::parse_view(a.view);
  const int modes = int(!a.sheet.empty()) + int(!a.video.empty());
  if (modes > 1) throw Error("render: give --sheet or --video, not both");
  if (a.video.empty() && a.out.empty()) throw Error("render: say where the picture goes with -o IMG.png");
  if (!a.video.empty() && !a.weights.empty()) throw Error("render: --weights poses a picture; a video follows the animation");
  if (!a.landmarks.empty() && modes > 0) throw Error("render: --landmarks draws on a picture, not on a sheet or video");
  if (!a.compare.empty() && a.landmarks.empty()) throw Error("render: --compare needs --landmarks, the set it is compared with");
  const FaceFile file = read_face_file(a.in);
  const rig::Rig& r = file.face;
  if (!a.video.empty()) {
    const auto& anim = file.animation;
    if (!anim) throw file_error(a.in, "has no animation of morph weights (make one with facerig animate)");
    render::VideoOptions vo;
    if (!a.size.empty()) std::tie(vo.width, vo.height) = render::parse_size(a.size);
    vo.fps = a.fps;
    vo.view = view;
    vo.audio = a.audio;
    Progress progress("render", 1, a.quiet);
    const auto res = render::write_video(a.video, r, *anim, vo, progress.callback());
    progress.done();
    std::printf("wrote %s (%d frames, %.2f s at %g fps, %.0f fps rendered)\n", a.video.string().c_str(), res.frames,
                res.seconds, a.fps, res.frames / std::max(1e-9, res.render_ms / 1000));
    return 0;
  }
  Image im;
  if (a.sheet == "caricature") {
    if (a.average.empty()) throw Error("render --sheet caricature: give the average face with --average AVG.glb");
    render::SheetOptions so;
    if (!a.size.empty()) std::tie(so.cell_width, so.cell_height) = render::parse_size(a.size);
    so.view = view;
    std::vector<double> factors;
    for (const auto& f : split_trimmed(a.factors, ',')) {
      double v = 0;
      if (!parse_number(f, v)) throw Error("--factors \"" + a.factors + "\": '" + std::string(f) + "' is not a number");
      factors.push_back(v);
    }
    const AverageFace average_face = read_average(a.average);
    const Mesh& average = average_face.mesh;
    const bool with_scale = caricature_with_scale(average_face, "");
    im = naming_file(a.in, [&] { return render::caricature_sheet(r.neutral, average, factors, with_scale, a.pca, so); });
  } else if (!a.sheet.empty()) {
    render::SheetOptions so;
    if (!a.size.empty()) std::tie(so.cell_width, so.cell_height) = render::parse_size(a.size);
    so.view = view;
    for (const auto& n : split_trimmed(a.shapes, ',')) so.shapes.emplace_back(n);
    so.vector_scale = a.vector_scale;
    im = naming_file(a.in, [&] { return render::figure_sheet(r, render::parse_sheet(a.sheet), so); });
  } else {
    auto [w, h] = a.size.empty() ? std::pair{640, 480} : render::parse_size(a.size);
    Eigen::MatrixXd V = r.neutral.V;
    if (!a.weights.empty()) {
      const rig::Weights weights = naming_option("--weights", [&] { return rig::parse_weights(a.weights); });
      V = naming_file(a.in, [&] { return rig::pose(r, weights); });
    }
    render::Renderer ren(w, h);
    if (a.landmarks.empty()) {
      ren.set_mesh(r.neutral);
      im = ren.draw(render::frame_camera(bounds(V), view, double(w) / double(h)), V);
    } else {
      im = render_with_landmarks(ren, r.neutral, V, a.landmarks, a.compare, view);
    }
  }
  write_image(a.out, im);
  print_written({a.out});
  return 0;
}


}  // namespace facerig::app
