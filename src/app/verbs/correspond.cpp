// facerig correspond: a scan, or every capture of a subject, in template correspondence.
#include "app/verbs.h"

#include <chrono>
#include <spdlog/spdlog.h>

#include "app/correspond_run.h"
#include "app/inputs.h"
#include "app/output.h"
#include "app/progress.h"
#include "core/error.h"
#include "io/mesh_io.h"
#include "landmarks/facerig48.h"

namespace facerig::app {
namespace fs = std::filesystem;

namespace {

struct Corresponded {
  correspond::CorrespondResult result;
  double read_ms = 0, write_ms = 0;
  std::vector<fs::path> written;
};

Corresponded correspond_one(const Mesh& scan, const landmarks::Landmarks& lm, const std::string& steps,
                            const std::string& source, const fs::path& out) {
  Corresponded c;
  correspond::CorrespondOptions opt;
  opt.steps = steps;
  c.result = correspond::correspond(scan, lm, opt, source);
  for (const auto& w : c.result.warnings) spdlog::warn("{}", w);
  const auto t = std::chrono::steady_clock::now();
  c.written = io::write_mesh(out, c.result.mesh);
  c.write_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  return c;
}

}  // namespace

int run_correspond(const CorrespondArgs& a) {
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); };
  if (!a.subject.empty()) {
    if (!a.scan.empty()) throw Error("correspond: give a SCAN or --subject, not both");
    if (a.format != "ply" && a.format != "obj" && a.format != "glb")
      throw Error("correspond: --format must be ply, obj or glb");
    const io::Subject s = io::read_subject(a.subject);
    SubjectRun run = correspond_subject(s, a.steps, a.out, a.format, a.trust_landmarks, a.quiet, a.method);
    Written written{std::move(run.written)};
    written.report(a.report.empty() ? a.out / "report.json" : a.report, run.report);
    return written.print();
  }
  if (a.scan.empty()) throw Error("correspond: give a SCAN (with --landmarks) or --subject DIR");
  if (a.landmarks.empty()) throw Error("correspond: " + a.scan.string() + ": --landmarks LM.json is required");
  auto t = Clock::now();
  const Mesh scan = read_mesh_in_units(a.scan);
  const landmarks::Landmarks lm = landmarks::read_landmarks(a.landmarks);
  const double read_ms = ms(t);
  Corresponded c = correspond_one(scan, lm, a.steps, a.scan.string() + " with " + a.landmarks.string(), a.out);
  Written written{std::move(c.written)};
  if (!a.report.empty()) {
    auto j = correspond_report(c.result);
    j["scan"] = a.scan.string();
    j["landmarks"] = a.landmarks.string();
    j["time_ms"]["read"] = read_ms;
    j["time_ms"]["write"] = c.write_ms;
    written.report(a.report, j);
  }
  return written.print();
}

}  // namespace facerig::app
