// Stanford PLY: ASCII and binary (both byte orders), per-vertex s/t or u/v, per-corner
// texcoord lists, vertex colours, "comment TextureFile NAME" for the texture, "comment units
// mm" for the units (facerig writes it, and reads it back).
#pragma once
#include <filesystem>
#include <string>
#include <string_view>

#include "core/mesh.h"

namespace facerig::io {

/// Reads a PLY file; polygons are triangulated as fans, vertex order kept.
Mesh read_ply(const std::filesystem::path& path, bool load_texture = true);

/// Parses PLY bytes held in memory (the texture is not loaded; its name is kept).
Mesh parse_ply(std::string_view bytes, const std::string& source);

/// Writes a PLY (binary little-endian unless `ascii`), and the texture as a PNG beside
/// it, named in a TextureFile comment. Returns the paths written.
std::vector<std::filesystem::path> write_ply(const std::filesystem::path& path, const Mesh& mesh,
                                             bool ascii = false);

}  // namespace facerig::io
