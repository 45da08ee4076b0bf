// Reading and writing a 60k-vertex scan in every format: the floor later stages are held to.
// Run: build/bench/io_bench  (--benchmark_filter=Read to pick)
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>

#include "geometry/mesh_query.h"
#include "io/mesh_io.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

// A 245 x 245 range-scan-like grid (60025 vertices, 119072 triangles) with UVs and a texture.
Mesh scan_like_mesh() {
  const int n = 245;
  Mesh m;
  m.V.resize(n * n, 3);
  m.TC.resize(n * n, 2);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int i = y * n + x;
      const double u = x / double(n - 1), v = y / double(n - 1);
      m.V.row(i) << 160 * u - 80, 220 * v - 110, -1000 + 40 * std::exp(-((u - .5) * (u - .5) + (v - .5) * (v - .5)) * 8);
      m.TC.row(i) << u, v;
    }
  m.F.resize(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const int a = y * n + x;
      m.F.row(f++) << a, a + 1, a + n + 1;
      m.F.row(f++) << a, a + n + 1, a + n;
    }
  m.FTC = m.F;
  m.texture.width = m.texture.height = 512;
  m.texture.channels = 3;
  m.texture.pixels.assign(512 * 512 * 3, 180);
  m.units = "mm";
  return m;
}

const fs::path& bench_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / "facerig-io-bench";
    fs::create_directories(d);
    const Mesh m = scan_like_mesh();
    io::write_mesh(d / "scan.obj", m);
    io::write_mesh(d / "scan.ply", m);
    io::WriteOptions ascii;
    ascii.ply_ascii = true;
    io::write_mesh(d / "scan-ascii.ply", m, ascii);
    io::write_mesh(d / "scan.glb", m);
    return d;
  }();
  return dir;
}

void read_file_bench(benchmark::State& state, const char* name) {
  const fs::path p = bench_dir() / name;
  for (auto _ : state) {
    Mesh m = io::read_mesh(p, {.load_texture = false});
    benchmark::DoNotOptimize(m.V.data());
  }
  state.counters["vertices"] = 60025;
  state.counters["MB"] = double(fs::file_size(p)) / 1e6;
}

void BM_ReadObj(benchmark::State& s) { read_file_bench(s, "scan.obj"); }
void BM_ReadPlyBinary(benchmark::State& s) { read_file_bench(s, "scan.ply"); }
void BM_ReadPlyAscii(benchmark::State& s) { read_file_bench(s, "scan-ascii.ply"); }
void BM_ReadGlb(benchmark::State& s) { read_file_bench(s, "scan.glb"); }

void BM_WriteFormat(benchmark::State& state, const char* name) {
  const Mesh m = scan_like_mesh();
  Mesh bare = m;
  bare.texture = {};  // time the geometry, not PNG encoding
  const fs::path p = bench_dir() / "out" / name;
  for (auto _ : state) io::write_mesh(p, bare);
}
void BM_WriteObj(benchmark::State& s) { BM_WriteFormat(s, "w.obj"); }
void BM_WritePly(benchmark::State& s) { BM_WriteFormat(s, "w.ply"); }
void BM_WriteGlb(benchmark::State& s) { BM_WriteFormat(s, "w.glb"); }

void BM_BuildMeshQuery(benchmark::State& state) {
  const Mesh m = scan_like_mesh();
  for (auto _ : state) {
    geometry::MeshQuery q(m.V, m.F);
    benchmark::DoNotOptimize(&q);
  }
}

void BM_ClosestPoint10k(benchmark::State& state) {
  const Mesh m = scan_like_mesh();
  const geometry::MeshQuery q(m.V, m.F);
  for (auto _ : state)
    for (int i = 0; i < 10000; ++i) {
      const Eigen::Vector3d p(-70 + (i % 100) * 1.4, -100 + (i / 100) * 2.0, -990);
      benchmark::DoNotOptimize(q.closest_point(p));
    }
  state.SetItemsProcessed(state.iterations() * 10000);
}

void BM_RayCast10k(benchmark::State& state) {
  const Mesh m = scan_like_mesh();
  const geometry::MeshQuery q(m.V, m.F);
  for (auto _ : state)
    for (int i = 0; i < 10000; ++i) {
      const Eigen::Vector3d o(-70 + (i % 100) * 1.4, -100 + (i / 100) * 2.0, -800);
      benchmark::DoNotOptimize(q.first_hit(o, Eigen::Vector3d(0, 0, -1)));
    }
  state.SetItemsProcessed(state.iterations() * 10000);
}

}  // namespace

BENCHMARK(BM_ReadObj)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadPlyBinary)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadPlyAscii)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadGlb)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteObj)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WritePly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteGlb)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildMeshQuery)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ClosestPoint10k)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RayCast10k)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
