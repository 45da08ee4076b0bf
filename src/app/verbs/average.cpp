// facerig average and caricature: the average face, and faces pushed from it or pulled to it.
#include "app/verbs.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "app/inputs.h"
#include "app/output.h"
#include "app/progress.h"
#include "caricature/average.h"
#include "caricature/caricature.h"
#include "core/error.h"
#include "core/files.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "rig/rig.h"

namespace facerig::app {
namespace fs = std::filesystem;

int run_average(const AverageArgs& a) {
  if (a.faces.size() < 2) throw Error("average: give two or more faces");
  if (a.texture_size < 16 || a.texture_size > 8192) throw Error("average: --texture-size must be 16 to 8192");
  std::vector<Mesh> faces;
  std::vector<std::string> names;
  Progress progress("read", int(a.faces.size()), a.quiet);
  for (const auto& p : a.faces) {
    faces.push_back(read_face(p).neutral);
    std::string name = p.stem().string();
    for (const auto& other : names)
      if (other == name) name = p.string();
    names.push_back(name);
    progress.update(int(faces.size()));
  }
  progress.done();
  caricature::AverageOptions o;
  o.with_scale = a.scale;
  o.texture_size = a.texture_size;
  const caricature::FaceAverage avg = caricature::average_faces(faces, names, o);
  nlohmann::json extras;
  extras["average"] = {{"of", names}, {"with_scale", a.scale}, {"component_rms_mm", avg.deviations},
                       {"note", "morph targets pc1.. are principal components, each one standard deviation; component_rms_mm: its RMS displacement per vertex"}};
  io::write_glb(a.out, avg.mesh, extras);
  Written written{{a.out}};
  written.report(a.report, avg.report);
  return written.print();
}

int run_caricature(const CaricatureArgs& a) {
  rig::Rig face = read_face(a.face);
  const AverageFace average = read_average(a.average);
  caricature::CaricatureOptions o;
  o.factor = a.factor;
  o.pca = a.pca;
  o.smooth = a.smooth;
  o.with_scale = caricature_with_scale(average, a.align);
  if (a.pca && std::none_of(average.mesh.targets.begin(), average.mesh.targets.end(),
                            [](const MorphTarget& t) { return t.name.rfind("pc", 0) == 0; }))
    throw file_error(a.average, "has no principal components (pc1, pc2, ...) for --pca (make it with facerig average)");
  face.neutral.V = naming_file(a.face, [&] { return caricature::caricature(face.neutral, average.mesh, o); });
  // A rig stays a rig: its shapes ride on the new neutral.
  const std::string ext = extension_of(a.out);
  if (ext == ".glb" && !face.shapes.empty()) {
    face.metadata["caricature"] = {{"average", a.average.string()}, {"factor", a.factor}, {"pca", a.pca}};
    rig::write_rig(a.out, face);
    print_written({a.out});
  } else {
    print_written(io::write_mesh(a.out, face.neutral));
  }
  return 0;
}


}  // namespace facerig::app
