// What verbs read, read one way: the units policy, faces (a rig or any mesh) and face models.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "io/gltf.h"
#include "io/mesh_io.h"
#include "reconstruct/model.h"
#include "rig/rig.h"

namespace facerig::app {

/// Units of a mesh whose file does not say them, where the verb has no --units (or it was
/// not given): millimetres, the units of faces in conventions.md.
inline constexpr const char* kDefaultUnits = "mm";

/// Checks a verb's --units value: "" (not given) or mm, cm, dm, m ("auto" too where
/// `allow_auto`). Throws "VERB --units: ..." with the accepted values.
void check_units_option(const std::string& units, const std::string& verb, bool allow_auto = false);

/// One units policy for every verb: a mesh whose file records its units (GLB, facerig's OBJ
/// and PLY headers) keeps them; one whose file does not is in `units` (the verb's --units,
/// checked) or, without it, in kDefaultUnits. Sets mesh.units accordingly.
void apply_units(Mesh& mesh, const std::string& units = {});

/// io::read_mesh, then apply_units.
Mesh read_mesh_in_units(const std::filesystem::path& path, const std::string& units = {},
                        const io::ReadOptions& options = {});

/// A face: a rig (.glb/.gltf: neutral + shapes) or any mesh (its morph targets become
/// shapes), its units by apply_units(neutral, units).
rig::Rig read_face(const std::filesystem::path& path, const std::string& units = {});

/// read_face, and the animation a glTF face holds (render --video), the file read once.
struct FaceFile {
  rig::Rig face;
  std::optional<io::MorphAnimation> animation;
};
FaceFile read_face_file(const std::filesystem::path& path, const std::string& units = {});

/// An average face (facerig average), the file read once: its mesh (its pc* morph targets are
/// the principal components; units by apply_units) and the facerig extras it records.
struct AverageFace {
  Mesh mesh;
  nlohmann::json facerig_extras = nlohmann::json::object();
};
AverageFace read_average(const std::filesystem::path& path);

/// A face model in template topology (facerig model build / import); throws naming the file
/// when its mean is not the subdivided template.
reconstruct::FaceModel read_template_model(const std::filesystem::path& path);

/// Whether a caricature against `average` aligns with a uniform scale: "rigid" no,
/// "similarity" yes, "" as the average was made (facerig average records it; yes without).
bool caricature_with_scale(const AverageFace& average, const std::string& align);

}  // namespace facerig::app
