#include "app/inputs.h"

#include "core/error.h"
#include "core/files.h"
#include "io/gltf.h"
#include "template/template.h"

namespace facerig::app {

void check_units_option(const std::string& units, const std::string& verb, bool allow_auto) {
  if (units.empty() || (allow_auto && units == "auto")) return;
  try {
    metres_per_unit(units);
  } catch (const Error& e) {
    throw Error(verb + " --units: " + e.what() + (allow_auto ? " or auto" : ""));
  }
}

void apply_units(Mesh& mesh, const std::string& units) {
  if (!mesh.units.empty()) return;
  mesh.units = units.empty() ? kDefaultUnits : units;
}

Mesh read_mesh_in_units(const std::filesystem::path& path, const std::string& units, const io::ReadOptions& options) {
  Mesh mesh = io::read_mesh(path, options);
  apply_units(mesh, units);
  return mesh;
}

namespace {
bool is_gltf(const std::filesystem::path& path) {
  const std::string ext = extension_of(path);
  return ext == ".glb" || ext == ".gltf";
}
}  // namespace

FaceFile read_face_file(const std::filesystem::path& path, const std::string& units) {
  FaceFile out;
  rig::Rig& r = out.face;
  if (is_gltf(path)) {
    rig::RigFile file = rig::read_rig_file(path);
    r = std::move(file.rig);
    out.animation = std::move(file.animation);
  } else {
    r.neutral = io::read_mesh(path);
    r.shapes = std::move(r.neutral.targets);
    r.neutral.targets.clear();
  }
  apply_units(r.neutral, units);
  return out;
}

rig::Rig read_face(const std::filesystem::path& path, const std::string& units) {
  if (is_gltf(path)) {
    rig::Rig r = rig::read_rig(path);
    apply_units(r.neutral, units);
    return r;
  }
  return std::move(read_face_file(path, units).face);
}

AverageFace read_average(const std::filesystem::path& path) {
  AverageFace out;
  if (is_gltf(path)) {
    io::GltfFile file = io::read_gltf_file(path);
    out.mesh = std::move(file.mesh);
    out.facerig_extras = std::move(file.facerig_extras);
  } else {
    out.mesh = io::read_mesh(path);
  }
  apply_units(out.mesh);
  return out;
}

reconstruct::FaceModel read_template_model(const std::filesystem::path& path) {
  reconstruct::FaceModel model = reconstruct::read_model(path);
  if (model.mean.V.rows() != face_template::kSubdividedVertices)
    throw file_error(path, "is not in template topology (" + std::to_string(model.mean.V.rows()) + " vertices, the template " +
                               std::to_string(face_template::kSubdividedVertices) + ")");
  return model;
}

bool caricature_with_scale(const AverageFace& average, const std::string& align) {
  if (align == "rigid") return false;
  if (align == "similarity") return true;
  if (!align.empty()) throw Error("--align must be rigid or similarity, not \"" + align + "\"");
  const nlohmann::json& extras = average.facerig_extras;
  if (extras.contains("average") && extras["average"].contains("with_scale"))
    return extras["average"]["with_scale"].get<bool>();
  return true;
}

}  // namespace facerig::app
