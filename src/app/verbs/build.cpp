// facerig build: a rig from a subject folder, or the average base of several.
#include "app/verbs.h"

#include <memory>

#include "app/detected.h"
#include "app/inputs.h"
#include "app/output.h"
#include "app/progress.h"
#include "core/error.h"
#include "io/subject.h"
#include "rig/average.h"
#include "rig/build.h"

namespace facerig::app {
namespace fs = std::filesystem;

namespace {
int run_build_average(const BuildArgs& a) {
  std::vector<io::Subject> subjects;
  std::vector<int> subject_of(a.average.size(), -1);
  int captures = 0;
  for (std::size_t i = 0; i < a.average.size(); ++i)
    if (!(fs::is_regular_file(a.average[i]) && a.average[i].extension() == ".glb")) {
      subject_of[i] = int(subjects.size());
      subjects.push_back(io::read_subject(a.average[i]));
      captures += int(subjects.back().captures.size());
    }
  Progress progress("build", captures, a.quiet);
  int done_before = 0;
  std::vector<rig::Rig> rigs;
  std::vector<std::string> names;
  nlohmann::ordered_json builds = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < a.average.size(); ++i) {
    std::string name;
    if (subject_of[i] < 0) {
      rigs.push_back(rig::read_rig(a.average[i]));
      name = a.average[i].stem().string();
    } else {
      const io::Subject& s = subjects[std::size_t(subject_of[i])];
      rig::BuildResult b = rig::build_rig(s, {}, [&](int done, int) { progress.update(done_before + done); });
      done_before += int(s.captures.size());
      rigs.push_back(std::move(b.rig));
      name = s.name.empty() ? a.average[i].filename().string() : s.name;
      builds[name] = std::move(b.report);
    }
    for (const auto& other : names)
      if (other == name) {
        name += '-';
        name += std::to_string(i + 1);
      }
    names.push_back(name);
  }
  rig::AverageResult avg = rig::average_rigs(rigs, names);
  rig::write_rig(a.out, avg.rig);
  Written written{{a.out}};
  avg.report["builds"] = std::move(builds);
  written.report(a.report, avg.report);
  return written.print();
}
}  // namespace

int run_build(const BuildArgs& a) {
  if (!a.average.empty()) {
    if (a.detect_landmarks || !a.model.empty()) throw Error("build: --detect-landmarks is for one subject, not --average");
    return run_build_average(a);
  }
  if (a.subject.empty()) throw Error("build: give a subject folder, or --average with several");
  if (a.detect_landmarks != !a.model.empty()) throw Error("build: --detect-landmarks and --model go together");
  io::Subject s = io::read_subject(a.subject, a.detect_landmarks);
  std::shared_ptr<SubjectDetector> detector;
  if (a.detect_landmarks) {
    detector = std::make_shared<SubjectDetector>();
    detector->model = read_template_model(a.model);
    detector->model_path = a.model;
    detector->accept_unsure = a.accept_unsure;
    detector->out_dir = a.out.parent_path() / (a.out.stem().string() + "-landmarks");
    s.detect_landmarks = [detector](const std::string& name, const fs::path& file, const Mesh& m, const geometry::MeshQuery& q,
                                    const std::string& source) { return (*detector)(name, file, m, q, source); };
  }
  Progress progress("build", int(s.captures.size()), a.quiet);
  rig::BuildOptions opt;
  opt.trust_landmarks = a.trust_landmarks;
  opt.correspond.method = a.method;
  rig::BuildResult b = rig::build_rig(s, opt, progress.callback());
  rig::write_rig(a.out, b.rig);
  Written written{{a.out}};
  if (detector) {
    b.report["detected_landmarks"] = detector->report;
    for (const auto& [name, entry] : detector->report.items()) written.add(fs::path(entry["file"].get<std::string>()));
  }
  written.report(a.report, b.report);
  return written.print();
}


}  // namespace facerig::app
