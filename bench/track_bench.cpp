// Correspondence of whole subjects by each method, timed stage by stage, with the drift of
// every expression against the subject's ground truth (gt/, as sim-dev and `facerig sample`
// write it; the same measure as scansim.py eval-correspondence's, over vertices within 1 mm of
// the true neutral).
//
// usage: track_bench [SUBJECT_DIR ...] [--method track|project|both]
// Without folders: the sample subject (written to a temporary folder) and, where ../shared is
// beside the checkout, every sim-dev subject with ground truth.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "correspond/drift.h"
#include "correspond/subject.h"
#include "io/mesh_io.h"
#include "io/subject.h"
#include "sample/sample_face.h"

namespace fs = std::filesystem;
using namespace facerig;

int main(int argc, char** argv) {
  std::vector<fs::path> subjects;
  std::string method = "both";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--method" && i + 1 < argc) method = argv[++i];
    else subjects.emplace_back(a);
  }
  if (subjects.empty()) {
    const fs::path tmp = fs::temp_directory_path() / "facerig-track-bench-sample";
    if (!fs::exists(tmp / "subject.json")) sample::write_sample_subject(tmp);
    subjects.push_back(tmp);
    const fs::path sim = fs::path(FACERIG_SOURCE_DIR) / ".." / "shared" / "data" / "sim-dev";
    if (fs::is_directory(sim))
      for (const auto& d : fs::directory_iterator(sim))
        if (fs::exists(d.path() / "subject.json") && fs::exists(d.path() / "gt")) subjects.push_back(d.path());
  }
  std::vector<std::string> methods = method == "both" ? std::vector<std::string>{"project", "track"}
                                                      : std::vector<std::string>{method};
  std::printf("%-16s %-9s %-10s %10s %7s %7s %8s %9s %9s %9s\n", "subject", "method", "capture", "drift mm", "p95",
              "unseen", "ms", "read ms", "match ms", "solve ms");
  for (const auto& dir : subjects) {
    const io::Subject s = io::read_subject(dir);
    const Mesh gt0 = io::read_mesh(dir / "gt" / "neutral.gt.obj", {.load_texture = false});
    for (const auto& m : methods) {
      correspond::CorrespondOptions o;
      o.method = m;
      const auto t0 = std::chrono::steady_clock::now();
      const auto caps = correspond::correspond_subject(s, o, false, {}, false);
      const double total = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      double sum = 0, sum95 = 0;
      int n = 0;
      for (const auto& c : caps) {
        const Mesh gt = io::read_mesh(dir / "gt" / (c.name + ".gt.obj"), {.load_texture = false});
        // Every vertex, as scansim.py eval-correspondence's "drift" counts them.
        const auto d = correspond::correspondence_drift(caps.front().result.mesh.V, c.result.mesh.V, gt0, gt, 1e9);
        const int unseen = c.tracked ? c.track.unseen : c.result.steps.back().missed;
        std::printf("%-16s %-9s %-10s %10.3f %7.3f %7d %8.0f %9.0f %9.0f %9.0f\n", s.name.c_str(), m.c_str(),
                    c.name.c_str(), d.mean, d.p95, unseen, c.result.total_ms, c.read_ms, c.track.match_ms,
                    c.track.solve_ms);
        if (c.name != "neutral") sum += d.mean, sum95 += d.p95, ++n;
      }
      std::printf("%-16s %-9s %-10s %10.3f %7.3f %7s %8.0f   (whole subject, read included, 2 cores)\n", s.name.c_str(), m.c_str(),
                  "MEAN", n ? sum / n : 0.0, n ? sum95 / n : 0.0, "", total);
    }
  }
  return 0;
}
