// Transfer of a rig's shapes (the sample: 6 expressions) onto a new 60k-vertex neutral scan,
// per method: correspondence of the scan plus the transfer itself, and the transfer alone; and
// the low-pass filter of the base's shapes (set up, and the 6 shapes filtered); and what
// `facerig arkit` computes: the scan corresponded and 52 shapes (the sample's six, cycled under
// ARKit's names) transferred onto it.
// Run: build/bench/transfer_bench
#include <benchmark/benchmark.h>

#include <filesystem>

#include "correspond/correspond.h"
#include "geometry/smooth_field.h"
#include "io/subject.h"
#include "rig/arkit.h"
#include "rig/build.h"
#include "sample/sample_face.h"
#include "transfer/transfer.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

struct Data {
  rig::Rig base;
  io::Capture target;  // another person's raw neutral scan
};

const Data& data() {
  static const Data d = [] {
    const fs::path a = fs::temp_directory_path() / "facerig-correspond-bench";
    if (!fs::exists(a / "subject.json")) sample::write_sample_subject(a);
    const fs::path b = fs::temp_directory_path() / "facerig-transfer-bench-s2";
    if (!fs::exists(b / "subject.json")) {
      sample::SampleOptions o;
      o.seed = 2;
      sample::write_sample_subject(b, o);
    }
    const io::Subject t = io::read_subject(b);
    return Data{rig::build_rig(io::read_subject(a)).rig, io::load_capture(t, *t.find("neutral"))};
  }();
  return d;
}

void BM_TransferScan(benchmark::State& state) {
  const Data& d = data();
  const auto method = transfer::Method(state.range(0));
  for (auto _ : state) {
    const auto c = correspond::correspond(d.target.mesh, d.target.landmarks, {}, "bench");
    benchmark::DoNotOptimize(transfer::transfer_shapes(d.base, c.mesh, method).shapes.data());
  }
  state.SetLabel(method == transfer::Method::bbox ? "bbox" : "deformation");
  state.counters["scan_vertices"] = double(d.target.mesh.V.rows());
  state.counters["shapes"] = double(d.base.shapes.size());
}

void BM_TransferOnly(benchmark::State& state) {
  const Data& d = data();
  const auto method = transfer::Method(state.range(0));
  const auto c = correspond::correspond(d.target.mesh, d.target.landmarks, {}, "bench");
  for (auto _ : state) benchmark::DoNotOptimize(transfer::transfer_shapes(d.base, c.mesh, method).shapes.data());
  state.SetLabel(method == transfer::Method::bbox ? "bbox" : "deformation");
}

void BM_ArkitScan(benchmark::State& state) {
  const Data& d = data();
  rig::Rig source;
  source.neutral = d.base.neutral;
  for (int k = 0; k < rig::kArkitCount; ++k)
    source.shapes.push_back({std::string(rig::arkit_names()[std::size_t(k)]), d.base.shapes[std::size_t(k) % d.base.shapes.size()].D});
  for (auto _ : state) {
    const auto c = correspond::correspond(d.target.mesh, d.target.landmarks, {}, "bench");
    benchmark::DoNotOptimize(transfer::transfer_shapes(source, c.mesh, transfer::Method::deformation).shapes.data());
  }
  state.counters["scan_vertices"] = double(d.target.mesh.V.rows());
  state.counters["shapes"] = double(source.shapes.size());
}

void BM_SmoothSetup(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    geometry::SmoothFieldData pre;
    geometry::smooth_field_precomputation(d.base.neutral.F, d.base.neutral.V.rows(), 30, pre);
    benchmark::DoNotOptimize(pre.L.nonZeros());
  }
}

void BM_SmoothShapes(benchmark::State& state) {
  const Data& d = data();
  geometry::SmoothFieldData pre;
  geometry::smooth_field_precomputation(d.base.neutral.F, d.base.neutral.V.rows(), 30, pre);
  for (auto _ : state)
    for (const auto& s : d.base.shapes) benchmark::DoNotOptimize(geometry::smooth_field(pre, s.D).data());
  state.counters["shapes"] = double(d.base.shapes.size());
}

}  // namespace

BENCHMARK(BM_SmoothSetup)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SmoothShapes)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TransferScan)->Arg(int(transfer::Method::bbox))->Arg(int(transfer::Method::deformation))->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TransferOnly)->Arg(int(transfer::Method::bbox))->Arg(int(transfer::Method::deformation))->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ArkitScan)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
