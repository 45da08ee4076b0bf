#include "io/mesh_io.h"

#include "core/error.h"
#include "core/files.h"
#include "io/gltf.h"
#include "io/obj.h"
#include "io/ply.h"

namespace facerig::io {
namespace fs = std::filesystem;

Mesh read_mesh(const fs::path& path, const ReadOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw file_error(path, "no such file");
  const std::string ext = extension_of(path);
  if (ext == ".obj") return read_obj(path, options.load_texture);
  if (ext == ".ply") return read_ply(path, options.load_texture);
  if (ext == ".glb" || ext == ".gltf") return read_gltf(path, options);
  throw file_error(path, "unknown mesh type '" + ext + "' (use .obj, .ply, .glb or .gltf)");
}

std::vector<fs::path> write_mesh(const fs::path& path, const Mesh& mesh, const WriteOptions& options) {
  const std::string ext = extension_of(path);
  if (ext == ".obj") return write_obj(path, mesh);
  if (ext == ".ply") return write_ply(path, mesh, options.ply_ascii);
  if (ext == ".glb") {
    write_glb(path, mesh, options.facerig_extras);
    return {path};
  }
  throw file_error(path, "cannot write mesh type '" + ext + "' (use .obj, .ply or .glb)");
}

}  // namespace facerig::io
