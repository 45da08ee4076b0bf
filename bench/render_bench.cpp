// Rendering the 18944-triangle rig at 640x480: one frame (pose, draw, read back), and a
// video end to end (render, read back, H.264 encode through ffmpeg), as frames per second.
// Run: build/bench/render_bench
#include <benchmark/benchmark.h>

#include <filesystem>

#include "io/subject.h"
#include "render/renderer.h"
#include "render/video.h"
#include "rig/animate.h"
#include "rig/build.h"
#include "sample/sample_face.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

const rig::Rig& bench_rig() {
  static const rig::Rig r = [] {
    const fs::path dir = fs::temp_directory_path() / "facerig-correspond-bench";
    if (!fs::exists(dir / "subject.json")) sample::write_sample_subject(dir);
    return rig::build_rig(io::read_subject(dir)).rig;
  }();
  return r;
}

void BM_DrawFrame640x480(benchmark::State& state) {
  const rig::Rig& r = bench_rig();
  render::Renderer ren(640, 480, int(state.range(0)));
  ren.set_mesh(r.neutral);
  const auto cam = render::frame_camera(bounds(r.neutral.V), render::View::front, 640.0 / 480.0);
  double t = 0;
  for (auto _ : state) {
    t += 0.05;
    const Eigen::MatrixXd V = r.neutral.V + (0.5 + 0.5 * std::sin(t)) * r.shapes[0].D;
    benchmark::DoNotOptimize(ren.draw(cam, V).pixels.data());
  }
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["triangles"] = double(r.neutral.F.rows());
  state.SetLabel(ren.device());
}

void BM_Video640x480(benchmark::State& state) {
  const rig::Rig& r = bench_rig();
  const auto anim = rig::animate(r, rig::parse_keys("0:neutral; 1:joy=1; 2:surprise=1"), 30, rig::Curve::smooth);
  int frames = 0;
  for (auto _ : state) frames += render::write_video(fs::temp_directory_path() / "facerig-bench.mp4", r, anim).frames;
  state.counters["fps"] = benchmark::Counter(double(frames), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_DrawFrame640x480)->Arg(4)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Video640x480)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK_MAIN();
