// One automatic landmark detection on a raw scan (facerig landmarks detect without the file
// reading): the scan's BVH, then the coarse search, the candidates' short fits, the final fit
// and the points. With ../shared/data: sim-dev's ict-s001 neutral (about 75k vertices, ICT-FaceKit
// with its expressions) and sfm-s001 neutral (about 50k, the Surrey Face Model with its six);
// without, a sample person's scan and a model of three other sample people.
// Run: build/bench/detect_bench
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>

#include "geometry/mesh_query.h"
#include "io/mesh_io.h"
#include "io/subject.h"
#include "reconstruct/detect.h"
#include "reconstruct/model.h"
#include "rig/build.h"
#include "sample/sample_face.h"

namespace fs = std::filesystem;
using namespace facerig;

namespace {

struct Case {
  reconstruct::FaceModel model;
  Mesh scan;
  std::string label;
};

fs::path sample_dir(unsigned seed) {
  const fs::path dir = fs::temp_directory_path() / ("facerig-detect-bench-s" + std::to_string(seed));
  sample::SampleOptions o;
  o.seed = seed;
  if (!fs::exists(dir / "subject.json")) sample::write_sample_subject(dir, o);
  return dir;
}

const Case& case_of(int which) {
  static std::map<int, Case> cases;
  if (auto it = cases.find(which); it != cases.end()) return it->second;
  Case c;
  const fs::path shared = fs::path(FACERIG_SOURCE_DIR) / "../shared/data";
  if (which == 0 && fs::exists(shared / "sim-dev/ict-s001") && fs::exists(shared / "ict")) {
    c.model = reconstruct::import_ict_model(shared / "ict", 100, {}, shared / "ict/expressions");
    c.scan = io::read_mesh(shared / "sim-dev/ict-s001/neutral.ply", {.load_texture = false});
    c.label = "sim-dev ict-s001 neutral, ICT-FaceKit 50 modes + 57 expressions";
  } else if (which == 1 && fs::exists(shared / "sim-dev/sfm-s001") && fs::exists(shared / "sfm")) {
    c.model = reconstruct::import_sfm_model(shared / "sfm/sfm_shape_3448.bin", shared / "sfm/expression_blendshapes_3448.bin", 100);
    c.scan = io::read_mesh(shared / "sim-dev/sfm-s001/neutral.ply", {.load_texture = false});
    c.label = "sim-dev sfm-s001 neutral, SFM 63 modes + 6 expressions";
  } else {
    std::vector<Mesh> faces;
    std::vector<rig::Rig> rigs;
    for (unsigned seed : {1u, 2u, 3u}) {
      rigs.push_back(rig::build_rig(io::read_subject(sample_dir(seed))).rig);
      faces.push_back(rigs.back().neutral);
    }
    c.model = reconstruct::model_from_faces(faces, {"s1", "s2", "s3"});
    reconstruct::set_expressions_from_rigs(c.model, rigs);
    c.scan = io::read_mesh(sample_dir(4) / "neutral.ply", {.load_texture = false});
    c.label = "sample person 4 neutral, a model of sample people 1-3";
  }
  c.label += " (" + std::to_string(c.scan.V.rows() / 1000) + "k vertices)";
  return cases.emplace(which, std::move(c)).first->second;
}

void BM_Detect(benchmark::State& state) {
  const Case& c = case_of(int(state.range(0)));
  for (auto _ : state) {
    const geometry::MeshQuery q(c.scan.V, c.scan.F);
    benchmark::DoNotOptimize(reconstruct::detect_landmarks(c.scan, q, c.model, {}, "bench").landmarks.P.data());
  }
  state.SetLabel(c.label);
}

}  // namespace

BENCHMARK(BM_Detect)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK_MAIN();
