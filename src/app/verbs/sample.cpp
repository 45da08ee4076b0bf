// facerig sample: a synthetic subject.
#include "app/verbs.h"

#include "app/output.h"
#include "app/progress.h"
#include "sample/sample_face.h"

namespace facerig::app {
namespace fs = std::filesystem;

int run_sample(const SampleArgs& a) {
  Progress progress("sample", 7, a.quiet);
  sample::SampleOptions opt;
  opt.seed = a.seed;
  const auto written = sample::write_sample_subject(a.out, opt, progress.callback());
  print_written(written);
  return 0;
}

}  // namespace facerig::app
