// facerig demo: the whole pipeline on built-in sample data.
#include "app/verbs.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "align/rigid.h"
#include "app/correspond_run.h"
#include "app/progress.h"
#include "core/files.h"
#include "correspond/drift.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "io/subject.h"
#include "landmarks/facerig48.h"
#include "render/renderer.h"
#include "render/sheet.h"
#include "render/video.h"
#include "rig/animate.h"
#include "rig/build.h"
#include "sample/sample_face.h"

namespace facerig::app {
namespace fs = std::filesystem;

int run_demo(const DemoArgs& a) {
  std::printf("facerig demo: everything below runs on facerig's own sample data\n\n");
  std::printf("1. sample subject (synthetic face, neutral + 6 expressions, range-scan-like)\n");
  const fs::path subject_dir = a.out / "sample";
  {
    Progress progress("   sample", 7, a.quiet);
    sample::SampleOptions opt;
    opt.seed = a.seed;
    sample::write_sample_subject(subject_dir, opt, progress.callback());
  }
  std::printf("   wrote %s\n\n", (subject_dir / "subject.json").string().c_str());

  std::printf("2. read the subject back and check it\n");
  const io::Subject s = io::read_subject(subject_dir);
  std::printf("   %-9s %8s %9s %10s %9s\n", "capture", "vertices", "triangles", "texture", "h (mm)");
  io::Capture neutral;
  for (const auto& e : s.captures) {
    io::Capture c = io::load_capture(s, e);
    const std::string tex = c.mesh.texture.empty()
                                ? (c.mesh.texture_name.empty() ? "-" : "(file)")
                                : std::to_string(c.mesh.texture.width) + "x" + std::to_string(c.mesh.texture.height);
    std::printf("   %-9s %8lld %9lld %10s %9.1f\n", e.name.c_str(), (long long)c.mesh.V.rows(),
                (long long)c.mesh.F.rows(), tex.c_str(), landmarks::face_size(c.landmarks));
    if (e.name == "neutral") neutral = std::move(c);
  }
  std::printf("   all 48 landmarks of every capture lie on their scans\n\n");

  std::printf("3. correspondence: template (48 landmarks, 74 triangles) subdivided llLL and projected\n");
  const fs::path corr_dir = a.out / "correspond";
  std::printf("   %-9s %8s %9s %8s %7s %8s %10s %8s\n", "capture", "vertices", "triangles", "missed", "flipped",
              "fallback", "resid mm", "ms");
  // Kept in memory: the drift below and the rig in step 5 use these results.
  const SubjectRun run = correspond_subject(s, "llLL", corr_dir, "ply", false, a.quiet);
  {
    for (std::size_t i = 0; i < s.captures.size(); ++i) {
      const auto& r = run.results[i].result;
      const auto& last = r.steps.back();
      std::printf("   %-9s %8lld %9lld %8d %7d %8d %10.4f %8.1f\n", s.captures[i].name.c_str(),
                  (long long)r.mesh.V.rows(), (long long)r.mesh.F.rows(), last.missed, last.flipped, last.fallback,
                  r.residual.mean, r.total_ms);
      if (s.captures[i].name == "neutral") neutral.mesh = r.mesh;
    }
    write_file_atomically(corr_dir / "report.json", run.report.dump(1) + "\n");
  }
  std::printf("   wrote %s/<capture>.ply (same 9648 vertex ids on every capture) and report.json\n\n",
              corr_dir.string().c_str());

  std::printf("   drift against the sample's ground truth (gt/): where vertex i lands vs where that skin point went\n");
  {
    const Mesh gt_neutral = io::read_mesh(subject_dir / "gt" / "neutral.gt.obj", {.load_texture = false});
    for (const auto& c : run.results) {
      const Mesh gt = io::read_mesh(subject_dir / "gt" / (c.name + ".gt.obj"), {.load_texture = false});
      const auto d = correspond::correspondence_drift(run.results.front().result.mesh.V, c.result.mesh.V, gt_neutral, gt);
      std::printf("   %-9s mean %.2f mm  p95 %.2f mm\n", c.name.c_str(), d.mean, d.p95);
    }
    std::printf("\n");
  }

  std::printf("4. the corresponded neutral as GLB (metres, units in extras), for any glTF viewer\n");
  const fs::path glb = a.out / "neutral.glb";
  io::write_glb(glb, neutral.mesh, {{"source", "facerig demo"}});
  std::printf("   wrote %s\n\n", glb.string().c_str());
  std::printf("5. rig: expressions aligned to the neutral (the head's motion from the face's stable region and the skin over the skull), displacement shapes as morph targets\n");
  {
    const rig::BuildResult b = rig::rig_from_correspondence(s, run.results);  // step 3's correspondence
    const fs::path rig_path = a.out / "rig.glb";
    rig::write_rig(rig_path, b.rig);
    write_file_atomically(a.out / "rig.report.json", b.report.dump(1) + "\n");
    // The sample knows the head motion it applied (gt/truth.json, the neutral unmoved): how far
    // the removed motion puts the face from the true one, mean over the rig's vertices.
    const auto truth = nlohmann::json::parse(read_file(subject_dir / "gt" / "truth.json"));
    std::printf("   %-9s %12s %11s %15s %14s %14s\n", "shape", "motion (deg)", "true (deg)", "motion err (mm)",
                "mean disp (mm)", "max disp (mm)");
    for (const auto& e : s.captures) {
      if (e.name == "neutral") continue;
      const align::RigidTransform& found = b.motion.at(e.name);
      const auto& tm = truth["captures"][e.name]["rigid_motion"];
      align::RigidTransform real;
      for (int r = 0; r < 3; ++r) {
        real.t[r] = tm["translation"][r].get<double>();
        for (int c = 0; c < 3; ++c) real.R(r, c) = tm["rotation"][r][c].get<double>();
      }
      const double err = (found.apply(b.rig.neutral.V) - real.apply(b.rig.neutral.V)).rowwise().norm().mean();
      const Eigen::VectorXd len = b.rig.find(e.name)->D.rowwise().norm();
      std::printf("   %-9s %12.2f %11.2f %15.2f %14.2f %14.2f\n", e.name.c_str(), found.rotation_degrees(),
                  real.rotation_degrees(), err, len.mean(), len.maxCoeff());
    }
    std::printf("   wrote %s (%.0f ms from the correspondence)\n", rig_path.string().c_str(), b.report["ms"].get<double>());
    std::printf("\n6. posed faces (P_0 + sum w_k M^k) and an animation of the weights\n");
    for (const char* w : {"joy=0.5", "joy=1", "joy=0.6,surprise=0.3", "anger=0.8,disgust=0.4"}) {
      Mesh face = b.rig.neutral;
      face.V = rig::pose(b.rig, rig::parse_weights(w));
      std::string name(w);
      std::replace(name.begin(), name.end(), ',', '-');
      std::replace(name.begin(), name.end(), '=', '-');
      const fs::path posed = a.out / ("posed-" + name + ".glb");
      io::write_glb(posed, face, {{"source", std::string("facerig demo: pose ") + w}});
      std::printf("   wrote %s\n", posed.string().c_str());
    }
    const std::string keys = "0:neutral; 1:joy=1; 2:joy=1,surprise=0.3; 3:surprise=1; 4:neutral";
    io::MorphAnimation anim = rig::animate(b.rig, rig::parse_keys(keys), 30, rig::Curve::smooth);
    anim.name = "keys: " + keys;
    const fs::path anim_path = a.out / "animation.glb";
    rig::write_animated_rig(anim_path, b.rig, anim, {{"keys", keys}, {"fps", 30}, {"curve", "smooth"}});
    std::printf("   wrote %s (%zu frames at 30 fps, eased: \"%s\")\n\n", anim_path.string().c_str(), anim.times.size(),
                keys.c_str());

    std::printf("7. pictures, offscreen (OpenGL through EGL), and a video of the animation\n");
    {
      render::Renderer ren(640, 480);
      ren.set_mesh(b.rig.neutral);
      const Eigen::MatrixXd V = rig::pose(b.rig, {{"joy", 0.6}, {"surprise", 0.3}});
      const fs::path pic = a.out / "posed-joy-0.6-surprise-0.3.png";
      write_image(pic, ren.draw(render::frame_camera(bounds(V), render::View::three_quarter, 640.0 / 480.0), V));
      std::printf("   wrote %s (%s)\n", pic.string().c_str(), ren.device().c_str());
    }
    for (const char* kind : {"expressions", "heatmap", "vectors"}) {
      const fs::path sheet = a.out / (std::string("sheet-") + kind + ".png");
      write_image(sheet, render::figure_sheet(b.rig, render::parse_sheet(kind)));
      std::printf("   wrote %s (the paper's %s)\n", sheet.string().c_str(),
                  std::string(kind) == "expressions" ? "Figure 4" : std::string(kind) == "heatmap" ? "Figure 3, bottom" : "Figure 3, middle");
    }
    if (std::system("ffmpeg -version >/dev/null 2>&1") == 0) {
      const fs::path video = a.out / "animation.mp4";
      Progress progress("   video", 1, a.quiet);
      const auto res = render::write_video(video, b.rig, anim, {}, progress.callback());
      progress.done();
      std::printf("   wrote %s (%d frames, %.1f s, H.264)\n", video.string().c_str(), res.frames, res.seconds);
    } else {
      std::printf("   (no ffmpeg: the video is left out; tools/setup.sh installs it)\n");
    }
    std::printf("\n");

    std::printf("8. the face speaks (espeak-ng phonemes -> visemes built in on the template, blinks, a light smile)\n");
    SpeakArgs sa;
    sa.rig = rig_path;
    sa.text = "Hello! I am the sample face of facerig, and I can speak.";
    sa.lang = "en-us";
    sa.expression = "joy=0.3";
    sa.video = std::system("ffmpeg -version >/dev/null 2>&1") == 0;
    sa.quiet = a.quiet;
    sa.out = a.out / "speech";
    run_speak(sa);
  }
  std::printf("done: outputs in %s\n", a.out.string().c_str());
  return 0;
}


}  // namespace facerig::app
