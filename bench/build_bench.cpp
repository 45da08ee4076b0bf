// `facerig build` of a 7-scan subject (the sample: neutral + 6 expressions, 60k-vertex class
// scans with textures) end to end: read, correspond, align, write the GLB. Aim: under 1 s on
// 2 cores. Run: build/bench/build_bench [--benchmark_filter=...]
// FACERIG_BENCH_SUBJECT=DIR times another subject folder (a sim-dev one, say) instead.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "correspond/subject.h"
#include "io/subject.h"
#include "rig/build.h"
#include "rig/rig.h"
#include "sample/sample_face.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

fs::path subject_dir() {
  if (const char* d = std::getenv("FACERIG_BENCH_SUBJECT")) return d;
  const fs::path dir = fs::temp_directory_path() / "facerig-correspond-bench";
  if (!fs::exists(dir / "subject.json")) sample::write_sample_subject(dir);
  return dir;
}

void BM_BuildRigEndToEnd(benchmark::State& state) {
  const fs::path dir = subject_dir();
  const fs::path out = fs::temp_directory_path() / "facerig-build-bench.glb";
  std::size_t shapes = 0;
  for (auto _ : state) {
    const rig::BuildResult b = rig::build_rig(io::read_subject(dir));
    rig::write_rig(out, b.rig);
    shapes = b.rig.shapes.size();
  }
  state.counters["captures"] = double(shapes + 1);
}

void BM_CorrespondSubject(benchmark::State& state) {
  const io::Subject s = io::read_subject(subject_dir());
  for (auto _ : state)
    benchmark::DoNotOptimize(correspond::correspond_subject(s, {}, false, {}, false).size());
}

void BM_RigFromCorrespondence(benchmark::State& state) {
  const io::Subject s = io::read_subject(subject_dir());
  const auto captures = correspond::correspond_subject(s, {}, false, {}, false);
  for (auto _ : state) benchmark::DoNotOptimize(rig::rig_from_correspondence(s, captures).rig.shapes.size());
}

void BM_WriteRigGlb(benchmark::State& state) {
  const rig::Rig r = rig::build_rig(io::read_subject(subject_dir())).rig;
  const fs::path out = fs::temp_directory_path() / "facerig-build-bench.glb";
  for (auto _ : state) rig::write_rig(out, r);
  state.counters["bytes"] = double(fs::file_size(out));
}

}  // namespace

BENCHMARK(BM_BuildRigEndToEnd)->Unit(benchmark::kMillisecond)->MinTime(3);
BENCHMARK(BM_CorrespondSubject)->Unit(benchmark::kMillisecond)->MinTime(2);
BENCHMARK(BM_RigFromCorrespondence)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteRigGlb)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
