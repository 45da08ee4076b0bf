// Writes the seeds of fuzz/corpus/ that are easier made by facerig than by hand: GLBs from
// io::encode_glb and a facerig-48 landmark file. Usage: fuzz_make_seeds CORPUS_DIR
// (`ninja -C build-fuzz fuzz_make_seeds`; not built by default).
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/files.h"
#include "core/mesh.h"
#include "io/gltf.h"
#include "landmarks/facerig48.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

// An n by n grid (mm): per-vertex UVs, colours, a 4x4 RGB texture, one morph target.
Mesh grid(int n, bool texture) {
  Mesh m;
  m.V.resize(n * n, 3);
  m.TC.resize(n * n, 2);
  m.VC.resize(n * n, 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int i = y * n + x;
      m.V.row(i) << 10.0 * x, 10.0 * y, std::sin(x + 0.5 * y);
      m.TC.row(i) << x / double(n - 1), y / double(n - 1);
      m.VC.row(i) << x / double(n - 1), y / double(n - 1), 0.5;
    }
  m.F.resize(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const int a = y * n + x, b = a + 1, c = a + n, d = c + 1;
      m.F.row(f++) << a, b, d;
      m.F.row(f++) << a, d, c;
    }
  m.FTC = m.F;
  if (texture) {
    m.texture.width = m.texture.height = 4;
    m.texture.channels = 3;
    m.texture.pixels.resize(4 * 4 * 3);
    for (std::size_t i = 0; i < m.texture.pixels.size(); ++i)
      m.texture.pixels[i] = static_cast<std::uint8_t>((i * 37) % 256);
  }
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n * n, 3);
  D.col(2).setConstant(1.5);
  m.targets.push_back({"viseme_aa", D});
  m.units = "mm";
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR (fuzz/corpus)\n", argv[0]);
    return 2;
  }
  try {
    const fs::path out = argv[1];
    fs::create_directories(out / "glb");
    fs::create_directories(out / "landmarks");
    // Per-vertex UVs, texture, morph target, units mm.
    write_file_atomically(out / "glb" / "grid_texture_morph.glb", io::encode_glb(grid(3, true)));
    // Seams split (per-corner UVs): _VERTEX_ID merges them back on read.
    Mesh seams = grid(2, false);
    seams.TC.resize(6, 2);
    seams.TC << 0, 0, 1, 0, 1, 1, 0, 1, 0.5, 0.5, 0.25, 0.75;
    seams.FTC.resize(2, 3);
    seams.FTC << 0, 1, 2, 3, 4, 5;
    seams.VC.resize(0, 3);
    seams.units = "cm";
    write_file_atomically(out / "glb" / "seams_vertex_id.glb", io::encode_glb(seams));
    // Bare: one triangle, no UVs, no colours, no targets, metres.
    Mesh tri;
    tri.V.resize(3, 3);
    tri.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
    tri.F.resize(1, 3);
    tri.F << 0, 1, 2;
    write_file_atomically(out / "glb" / "triangle.glb", io::encode_glb(tri));

    landmarks::Landmarks l;
    for (int i = 0; i < landmarks::kCount; ++i) l.P.row(i) << i * 1.5, 2.0 * i - 40, -0.25 * i;
    write_file_atomically(out / "landmarks" / "numbered.landmarks.json",
                          landmarks::landmarks_to_json(l, {{"source", "fuzz seed"}}).dump(1) + "\n");
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
