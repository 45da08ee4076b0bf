// Correspondence of one sample scan (60k-vertex class), compute and file parsing apart.
// Run: build/bench/correspond_bench
#include <benchmark/benchmark.h>

#include <filesystem>

#include "correspond/correspond.h"
#include "geometry/mesh_query.h"
#include "io/mesh_io.h"
#include "io/subject.h"
#include "sample/sample_face.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

const io::Capture& sample_capture() {
  static const io::Capture capture = [] {
    const fs::path dir = fs::temp_directory_path() / "facerig-correspond-bench";
    if (!fs::exists(dir / "subject.json")) sample::write_sample_subject(dir);
    const io::Subject s = io::read_subject(dir);
    return io::load_capture(s, *s.find("joy"));
  }();
  return capture;
}

void BM_ParseScanPly(benchmark::State& state) {
  sample_capture();
  const fs::path p = fs::temp_directory_path() / "facerig-correspond-bench" / "joy.ply";
  for (auto _ : state) benchmark::DoNotOptimize(io::read_mesh(p, {.load_texture = false}).V.data());
  state.counters["vertices"] = double(sample_capture().mesh.V.rows());
}

void BM_CorrespondCompute(benchmark::State& state) {
  const io::Capture& c = sample_capture();
  correspond::CorrespondOptions opt;
  for (auto _ : state) benchmark::DoNotOptimize(correspond::correspond(c.mesh, c.landmarks, opt, "bench").mesh.V.data());
  state.counters["scan_vertices"] = double(c.mesh.V.rows());
}

void BM_CorrespondWithoutBvhBuild(benchmark::State& state) {
  const io::Capture& c = sample_capture();
  const geometry::MeshQuery q(c.mesh.V, c.mesh.F);
  correspond::CorrespondOptions opt;
  for (auto _ : state) benchmark::DoNotOptimize(correspond::correspond(c.mesh, q, c.landmarks, opt, "bench").mesh.V.data());
}

void BM_BuildScanBvh(benchmark::State& state) {
  const io::Capture& c = sample_capture();
  for (auto _ : state) {
    geometry::MeshQuery q(c.mesh.V, c.mesh.F);
    benchmark::DoNotOptimize(&q);
  }
}

}  // namespace

BENCHMARK(BM_ParseScanPly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildScanBvh)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CorrespondWithoutBvhBuild)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CorrespondCompute)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
