// Reading and writing meshes by file extension: OBJ (+MTL + texture), PLY, glTF/GLB.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/mesh.h"

namespace facerig::io {

struct ReadOptions {
  std::string gltf_mesh;     // glTF: the mesh (or node) name to read when there are several
  std::string morph_target;  // glTF: apply this morph target at weight 1 to the base shape
  bool load_texture = true;  // read the texture image the file names
};

/// Reads .obj, .ply, .glb or .gltf. The result passed validate_mesh; vertex order is
/// the file's; mesh.units as the file records them (GLB extras, facerig's "# units" OBJ and
/// "comment units" PLY headers), "" where it does not. Throws facerig::Error naming the file
/// and the problem.
Mesh read_mesh(const std::filesystem::path& path, const ReadOptions& options = {});

struct WriteOptions {
  bool ply_ascii = false;         // PLY: ASCII instead of binary little-endian
  nlohmann::json facerig_extras;  // GLB: more keys for asset.extras.facerig
};

/// Writes by extension (.obj with .mtl and a .png texture beside it, .ply, .glb),
/// atomically: after an error no output file is left. Returns every path written.
std::vector<std::filesystem::path> write_mesh(const std::filesystem::path& path, const Mesh& mesh,
                                              const WriteOptions& options = {});

}  // namespace facerig::io
