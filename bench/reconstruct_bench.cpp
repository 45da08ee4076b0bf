// One reconstruction from a photo: the fit alone (camera, 50 shape coefficients, the model's
// expressions, the jaw contour, the noise re-estimated), with and without the expressions, and
// the fit with the texture. With ../shared/data, ICT-FaceKit's model
// and the sim-dev photo; without, a model of the sample people and their projected landmarks.
// Run: build/bench/reconstruct_bench
#include <benchmark/benchmark.h>

#include <filesystem>

#include "landmarks/pts.h"
#include "reconstruct/model.h"
#include "reconstruct/reconstruct.h"
#include "rig/build.h"
#include "sample/sample_face.h"
#include "io/subject.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

struct Data {
  reconstruct::FaceModel model;
  Image photo;
  landmarks::Points2D points;
  std::string label;
};

const Data& data() {
  static const Data d = [] {
    Data out;
    const fs::path shared = fs::path(FACERIG_SOURCE_DIR) / "../shared/data";
    const fs::path photo = shared / "sim-dev/photo-ict-s001";
    if (fs::exists(photo / "photo.pts") && fs::exists(shared / "ict")) {
      out.model = reconstruct::import_ict_model(shared / "ict", 50, {}, shared / "ict/expressions");
      out.photo = read_image(photo / "photo.png");
      out.points = landmarks::read_pts(photo / "photo.pts");
      out.label = "ICT-FaceKit 50 modes + " + std::to_string(out.model.expressions.size()) + " expressions, sim-dev photo-ict-s001";
      return out;
    }
    std::vector<Mesh> faces;
    for (unsigned seed : {1u, 2u, 3u}) {
      const fs::path dir = fs::temp_directory_path() / ("facerig-reconstruct-bench-s" + std::to_string(seed));
      sample::SampleOptions o;
      o.seed = seed;
      if (!fs::exists(dir / "subject.json")) sample::write_sample_subject(dir, o);
      faces.push_back(rig::build_rig(io::read_subject(dir)).rig.neutral);
    }
    out.model = reconstruct::model_from_faces(faces, {"s1", "s2", "s3"});
    reconstruct::Camera c;
    c.scale = 2.5;
    c.cx = c.cy = 320;
    const auto layout = reconstruct::completed(out.model.ibug68);
    for (int k = 1; k <= 68; ++k) {
      const Eigen::Vector2d uv = c.project(layout[std::size_t(k - 1)]->on(out.model.mean.V, out.model.mean.F).transpose());
      out.points.ibug.push_back(k);
      out.points.P.conservativeResize(k, 2);
      out.points.P.row(k - 1) << uv.x() + 0.5, uv.y() + 0.5;
    }
    out.photo.width = out.photo.height = 640;
    out.photo.channels = 3;
    out.photo.pixels.assign(640 * 640 * 3, 160);
    out.label = "sample model, 2 modes";
    return out;
  }();
  return d;
}

// Arg 1: with the model's expressions (the default), 0: identity only.
void BM_Fit(benchmark::State& state) {
  const Data& d = data();
  reconstruct::FitOptions o;
  o.expressions = state.range(0) != 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        reconstruct::fit_to_landmarks(d.model, d.points, d.photo.width, d.photo.height, o, "bench").V.data());
  state.SetLabel(d.label + (o.expressions ? "" : ", expressions off"));
}

void BM_FitAndTexture(benchmark::State& state) {
  const Data& d = data();
  reconstruct::ReconstructOptions o;
  o.texture_size = int(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(reconstruct::reconstruct(d.model, d.photo, d.points, o, "bench").face.V.data());
  state.SetLabel(d.label);
}

}  // namespace

BENCHMARK(BM_Fit)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitAndTexture)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
