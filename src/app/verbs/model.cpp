// facerig model build | import: face models in template topology.
#include "app/verbs.h"

#include <cstdio>

#include "app/inputs.h"
#include "app/output.h"
#include "app/progress.h"
#include "core/error.h"
#include "reconstruct/model.h"

namespace facerig::app {
namespace fs = std::filesystem;

int run_model_build(const ModelArgs& a) {
  std::vector<Mesh> faces;
  std::vector<std::string> names;
  std::vector<rig::Rig> rigs;
  for (const auto& p : a.faces) {
    rigs.push_back(read_face(p));
    faces.push_back(rigs.back().neutral);
    names.push_back(p.stem().string());
  }
  reconstruct::FaceModel m = reconstruct::model_from_faces(faces, names, a.max_modes, a.scale);
  // Rigs bring their expressions: the model fits a scan that smiles (landmarks detect).
  for (std::size_t i = 0; i < rigs.size(); ++i)
    if (rigs[i].neutral.V.rows() != m.mean.V.rows()) throw file_error(a.faces[i], "is not in the others' topology");
  reconstruct::set_expressions_from_rigs(m, rigs);
  reconstruct::write_model(a.out, m);
  print_written({a.out});
  return 0;
}

int run_model_import(const ModelArgs& a) {
  if (a.ict.empty() == a.sfm.empty()) throw Error("model import: give --ict DIR or --sfm SHAPE.bin");
  Progress progress("import", 1, a.quiet);
  const reconstruct::FaceModel m =
      !a.ict.empty() ? reconstruct::import_ict_model(a.ict, a.max_modes, progress.callback(), a.expressions)
                     : reconstruct::import_sfm_model(a.sfm, a.expressions, a.max_modes);
  progress.done();
  reconstruct::write_model(a.out, m);
  const auto rms = m.mode_rms();
  std::printf("%zu modes; the first moves the face by %.2f mm RMS, the last by %.2f\n", m.modes.size(),
              rms.empty() ? 0.0 : rms.front(), rms.empty() ? 0.0 : rms.back());
  if (m.resampling)
    std::printf("the mean's shading against the source's: %.2f deg mean, %.2f p95 (%.2f, %.2f on the flat triangles; "
                "moved %.3f mm mean, %.3f max)\n",
                m.resampling->smooth_mean_deg, m.resampling->smooth_p95_deg, m.resampling->flat_mean_deg,
                m.resampling->flat_p95_deg, m.resampling->moved_mean_mm, m.resampling->moved_max_mm);
  print_written({a.out});
  return 0;
}


}  // namespace facerig::app
