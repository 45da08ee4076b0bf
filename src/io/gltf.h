// glTF 2.0 (tinygltf): read .gltf/.glb meshes with UVs, base-colour texture and morph
// targets; write .glb in metres with the source units recorded in asset.extras.facerig.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/mesh.h"
#include "io/mesh_io.h"

namespace facerig::io {

/// Reads one mesh of a glTF file (all its triangle primitives, concatenated). Positions
/// are as stored (node transforms are not applied), converted from metres into the units
/// recorded by facerig where present (mesh.units says which). Morph target names come
/// from extras.targetNames.
Mesh read_gltf(const std::filesystem::path& path, const ReadOptions& options = {});

/// Parses GLB bytes held in memory; `source` names it in errors.
Mesh parse_glb(std::string_view bytes, const std::string& source, const ReadOptions& options = {});

/// The asset.extras.facerig object of a glTF file ({} when absent).
nlohmann::json read_gltf_facerig_extras(const std::filesystem::path& path);

/// Morph-target weights over time: a glTF animation of the mesh node's "weights".
struct MorphAnimation {
  std::string name = "animation";
  std::vector<double> times;  // seconds, increasing
  Eigen::MatrixXd weights;    // #times by #targets
};

/// The first animation of a glTF file that drives morph weights (a node's "weights" path),
/// sampled as stored: times and #times by #targets weights. std::nullopt when there is none.
/// CUBICSPLINE samplers keep their values (tangents dropped).
std::optional<MorphAnimation> read_gltf_animation(const std::filesystem::path& path);

/// What facerig reads from a glTF file, the file read and parsed once: the mesh (as
/// read_gltf), asset.extras.facerig ({} when absent) and the first morph-weight animation (as
/// read_gltf_animation).
struct GltfFile {
  Mesh mesh;
  nlohmann::json facerig_extras = nlohmann::json::object();
  std::optional<MorphAnimation> animation;
};
GltfFile read_gltf_file(const std::filesystem::path& path, const ReadOptions& options = {});

/// Encodes a mesh as GLB bytes: positions in metres (mesh.units, "m" when empty), normals,
/// per-vertex UVs (seams split, with a _VERTEX_ID attribute so they merge back on read),
/// colours, the texture embedded as PNG, one morph target per entry of mesh.targets.
std::string encode_glb(const Mesh& mesh, const nlohmann::json& facerig_extras = {},
                       const MorphAnimation* animation = nullptr);

/// encode_glb, written atomically.
void write_glb(const std::filesystem::path& path, const Mesh& mesh,
               const nlohmann::json& facerig_extras = {}, const MorphAnimation* animation = nullptr);

}  // namespace facerig::io
