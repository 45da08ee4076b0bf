// Wavefront OBJ (tinyobjloader), with its MTL and diffuse texture; "# units mm" among the
// opening comments records the units (facerig writes it, and reads it back).
#pragma once
#include <filesystem>
#include <string>
#include <string_view>

#include "core/mesh.h"

namespace facerig::io {

/// Reads an OBJ file; quads and polygons are triangulated, vertices kept in file order
/// (unused ones too). The first material's map_Kd becomes the texture.
Mesh read_obj(const std::filesystem::path& path, bool load_texture = true);

/// Parses OBJ text held in memory (no MTL, no texture); `source` names it in errors.
Mesh parse_obj(std::string_view text, const std::string& source);

/// Writes PATH.obj, and where the mesh has a texture PATH.mtl and PATH.png beside it.
/// Returns the paths written.
std::vector<std::filesystem::path> write_obj(const std::filesystem::path& path, const Mesh& mesh);

}  // namespace facerig::io
