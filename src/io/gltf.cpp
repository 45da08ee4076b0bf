#include "io/gltf.h"

#include <tiny_gltf.h>

#include <cstring>
#include <map>
#include <spdlog/spdlog.h>
#include <sstream>

#include "core/error.h"
#include "core/files.h"

namespace facerig::io {
namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------- reading

int component_count(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;
  }
}

int component_size(int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT: case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT: case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return 8;
    default: return 0;
  }
}

double read_component(const unsigned char* p, int ct, bool normalized) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: { std::int8_t v; std::memcpy(&v, p, 1); return normalized ? std::max(v / 127.0, -1.0) : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: { std::int16_t v; std::memcpy(&v, p, 2); return normalized ? std::max(v / 32767.0, -1.0) : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t v; std::memcpy(&v, p, 2); return normalized ? v / 65535.0 : v; }
    case TINYGLTF_COMPONENT_TYPE_INT: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float v; std::memcpy(&v, p, 4); return v; }
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: { double v; std::memcpy(&v, p, 8); return v; }
    default: return 0;
  }
}

// Where `count` elements of `elem` bytes start in a buffer view region (nullptr when count
// is 0), checking every byte is inside it; `stride` is set to the view's.
const unsigned char* view_data(const tinygltf::Model& model, int view_index, std::size_t byte_offset,
                               std::size_t count, std::size_t elem, std::size_t& stride,
                               const std::string& what) {
  if (view_index < 0 || view_index >= int(model.bufferViews.size()))
    throw Error(what + " names buffer view " + std::to_string(view_index) + ", which does not exist");
  const tinygltf::BufferView& view = model.bufferViews[view_index];
  if (view.buffer < 0 || view.buffer >= int(model.buffers.size()))
    throw Error(what + ": its buffer view names a missing buffer");
  const auto& data = model.buffers[view.buffer].data;
  stride = view.byteStride ? view.byteStride : elem;
  if (count == 0) return nullptr;
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
    throw Error(what + ": buffer view lies outside its buffer");
  if (byte_offset > view.byteLength || elem > view.byteLength - byte_offset ||
      (count - 1) > (view.byteLength - byte_offset - elem) / stride)
    throw Error(what + ": accessor reads past the end of its buffer view");
  return data.data() + view.byteOffset + byte_offset;
}

// Reads `count * ncomp` values from a buffer view region, checking every byte is inside it.
void read_view(const tinygltf::Model& model, int view_index, std::size_t byte_offset,
               std::size_t count, int ncomp, int ct, bool normalized, double* out,
               const std::string& what) {
  const int cs = component_size(ct);
  std::size_t stride = 0;
  const unsigned char* base =
      view_data(model, view_index, byte_offset, count, std::size_t(cs) * ncomp, stride, what);
  for (std::size_t i = 0; i < count; ++i)
    for (int k = 0; k < ncomp; ++k)
      out[i * ncomp + k] = read_component(base + i * stride + std::size_t(k) * cs, ct, normalized);
}

// The accessor's values as doubles (#count by ncomp), sparse substitution included.
Eigen::MatrixXd read_accessor(const tinygltf::Model& model, int index, int want_components,
                              const std::string& what) {
  if (index < 0 || index >= int(model.accessors.size()))
    throw Error(what + " names accessor " + std::to_string(index) + ", which does not exist");
  const tinygltf::Accessor& a = model.accessors[index];
  const int ncomp = component_count(a.type);
  const int cs = component_size(a.componentType);
  if (ncomp == 0 || cs == 0) throw Error(what + ": unsupported accessor type");
  if (want_components && ncomp != want_components)
    throw Error(what + ": expected " + std::to_string(want_components) + " components, found " +
                std::to_string(ncomp));
  if (a.count > (std::size_t(1) << 28)) throw Error(what + ": accessor count is implausibly large");
  // The count must be backed by bytes before it is allocated: its view must hold it, and
  // one without a view (zeros but for its sparse entries) may not outnumber the buffers' bytes.
  if (a.bufferView >= 0) {
    std::size_t stride = 0;
    view_data(model, a.bufferView, a.byteOffset, a.count, std::size_t(cs) * ncomp, stride, what);
  } else {
    std::size_t bytes = 0;
    for (const auto& b : model.buffers) bytes += b.data.size();
    if (a.count > bytes)
      throw Error(what + ": accessor without a buffer view claims " + std::to_string(a.count) +
                  " elements, more than the file's " + std::to_string(bytes) + " buffer bytes");
  }
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M =
      Eigen::MatrixXd::Zero(Eigen::Index(a.count), ncomp);
  if (a.bufferView >= 0)
    read_view(model, a.bufferView, a.byteOffset, a.count, ncomp, a.componentType, a.normalized,
              M.data(), what);
  if (a.sparse.isSparse) {
    const std::size_t n = std::size_t(a.sparse.count);
    if (a.sparse.count < 0 || n > a.count) throw Error(what + ": bad sparse count");
    std::vector<double> ids(n), values(n * ncomp);
    read_view(model, a.sparse.indices.bufferView, a.sparse.indices.byteOffset, n, 1,
              a.sparse.indices.componentType, false, ids.data(), what + " (sparse indices)");
    read_view(model, a.sparse.values.bufferView, a.sparse.values.byteOffset, n, ncomp,
              a.componentType, a.normalized, values.data(), what + " (sparse values)");
    for (std::size_t i = 0; i < n; ++i) {
      if (!(ids[i] >= 0 && ids[i] < double(a.count))) throw Error(what + ": sparse index out of range");
      for (int k = 0; k < ncomp; ++k) M(Eigen::Index(ids[i]), k) = values[i * ncomp + k];
    }
  }
  return M;
}

std::vector<std::string> target_names(const tinygltf::Mesh& mesh, std::size_t count) {
  std::vector<std::string> names;
  auto take = [&](const tinygltf::Value& extras) {
    if (!extras.Has("targetNames")) return;
    const tinygltf::Value& list = extras.Get("targetNames");
    if (!list.IsArray()) return;
    for (std::size_t i = 0; i < list.ArrayLen(); ++i)
      names.push_back(list.Get(int(i)).IsString() ? list.Get(int(i)).Get<std::string>() : "");
  };
  take(mesh.extras);
  if (names.empty() && !mesh.primitives.empty()) take(mesh.primitives[0].extras);
  names.resize(std::max(names.size(), count));
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i].empty()) names[i] = "target_" + std::to_string(i);
  names.resize(count);
  return names;
}

// Triangle corner lists from a primitive's indices (or implicit order) and its mode.
std::vector<std::array<int, 3>> primitive_triangles(const tinygltf::Model& model,
                                                    const tinygltf::Primitive& prim,
                                                    std::size_t vertex_count, const std::string& what) {
  std::vector<int> ids;
  if (prim.indices >= 0) {
    const Eigen::MatrixXd I = read_accessor(model, prim.indices, 1, what + " indices");
    ids.resize(std::size_t(I.rows()));
    for (Eigen::Index i = 0; i < I.rows(); ++i) {
      if (!(I(i, 0) >= 0 && I(i, 0) < double(vertex_count)))
        throw Error(what + ": index " + std::to_string(I(i, 0)) + " at position " + std::to_string(i) +
                    " is out of range (" + std::to_string(vertex_count) + " vertices)");
      ids[std::size_t(i)] = int(I(i, 0));
    }
  } else {
    ids.resize(vertex_count);
    for (std::size_t i = 0; i < vertex_count; ++i) ids[i] = int(i);
  }
  std::vector<std::array<int, 3>> tris;
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    for (std::size_t i = 0; i + 2 < ids.size(); i += 3) tris.push_back({ids[i], ids[i + 1], ids[i + 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (std::size_t i = 0; i + 2 < ids.size(); ++i)
      tris.push_back(i % 2 ? std::array<int, 3>{ids[i + 1], ids[i], ids[i + 2]}
                           : std::array<int, 3>{ids[i], ids[i + 1], ids[i + 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (std::size_t i = 1; i + 1 < ids.size(); ++i) tris.push_back({ids[0], ids[i], ids[i + 1]});
  }
  return tris;
}

Mesh mesh_from_model(const tinygltf::Model& model, const std::string& source,
                     const ReadOptions& options) {
  if (model.meshes.empty()) throw Error(source + ": glTF file holds no mesh");
  int mesh_index = -1;
  if (!options.gltf_mesh.empty()) {
    for (std::size_t i = 0; i < model.meshes.size(); ++i)
      if (model.meshes[i].name == options.gltf_mesh) mesh_index = int(i);
    for (const auto& node : model.nodes)
      if (mesh_index < 0 && node.name == options.gltf_mesh && node.mesh >= 0 &&
          node.mesh < int(model.meshes.size()))
        mesh_index = node.mesh;
    if (mesh_index < 0) {
      std::string names;
      for (const auto& m : model.meshes) names += (names.empty() ? "" : ", ") + m.name;
      throw Error(source + ": no mesh or node named '" + options.gltf_mesh + "' (meshes: " + names + ")");
    }
  } else if (model.meshes.size() == 1) {
    mesh_index = 0;
  } else {
    std::string names;
    for (const auto& m : model.meshes) names += (names.empty() ? "" : ", ") + m.name;
    throw Error(source + ": holds " + std::to_string(model.meshes.size()) +
                " meshes; name one (gltf_mesh): " + names);
  }
  const tinygltf::Mesh& gm = model.meshes[mesh_index];
  const std::string what = source + ": mesh '" + gm.name + "'";

  std::vector<Eigen::MatrixXd> Vs, UVs, Cs, IDs;
  std::vector<std::vector<Eigen::MatrixXd>> Ds;
  std::vector<std::array<int, 3>> tris;
  std::size_t offset = 0, ntargets = 0;
  bool all_uv = true, all_colour = true, all_ids = true;
  int textured_material = -1;
  for (std::size_t p = 0; p < gm.primitives.size(); ++p) {
    const tinygltf::Primitive& prim = gm.primitives[p];
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN)
      continue;  // points and lines are not surfaces
    const std::string pw = what + " primitive " + std::to_string(p);
    auto attr = [&](const char* name) {
      auto it = prim.attributes.find(name);
      return it == prim.attributes.end() ? -1 : it->second;
    };
    if (attr("POSITION") < 0) throw Error(pw + " has no POSITION");
    Eigen::MatrixXd V = read_accessor(model, attr("POSITION"), 3, pw + " POSITION");
    const std::size_t nv = std::size_t(V.rows());
    // Checks the row count and hands the matrix on without a copy (morph targets are many).
    auto same_rows = [&](Eigen::MatrixXd&& M, const char* name) -> Eigen::MatrixXd&& {
      if (std::size_t(M.rows()) != nv)
        throw Error(pw + ": " + name + " has " + std::to_string(M.rows()) + " entries, POSITION " +
                    std::to_string(nv));
      return std::move(M);
    };
    if (attr("TEXCOORD_0") >= 0) UVs.push_back(same_rows(read_accessor(model, attr("TEXCOORD_0"), 2, pw + " TEXCOORD_0"), "TEXCOORD_0"));
    else all_uv = false;
    if (attr("COLOR_0") >= 0) {
      Eigen::MatrixXd C = same_rows(read_accessor(model, attr("COLOR_0"), 0, pw + " COLOR_0"), "COLOR_0");
      if (C.cols() < 3) throw Error(pw + ": COLOR_0 has fewer than 3 components");
      Cs.push_back(C.leftCols(3));
    } else {
      all_colour = false;
    }
    if (attr("_VERTEX_ID") >= 0) IDs.push_back(same_rows(read_accessor(model, attr("_VERTEX_ID"), 1, pw + " _VERTEX_ID"), "_VERTEX_ID"));
    else all_ids = false;
    if (p == 0 || ntargets == 0) ntargets = prim.targets.size();
    if (prim.targets.size() != ntargets)
      throw Error(pw + " has " + std::to_string(prim.targets.size()) + " morph targets, primitive 0 " +
                  std::to_string(ntargets));
    std::vector<Eigen::MatrixXd> D;
    for (std::size_t t = 0; t < prim.targets.size(); ++t) {
      auto it = prim.targets[t].find("POSITION");
      if (it == prim.targets[t].end()) D.push_back(Eigen::MatrixXd::Zero(Eigen::Index(nv), 3));
      else D.push_back(same_rows(read_accessor(model, it->second, 3, pw + " target " + std::to_string(t)), "morph target"));
    }
    Ds.push_back(std::move(D));
    for (auto t : primitive_triangles(model, prim, nv, pw))
      tris.push_back({t[0] + int(offset), t[1] + int(offset), t[2] + int(offset)});
    if (textured_material < 0 && prim.material >= 0 && prim.material < int(model.materials.size()))
      textured_material = prim.material;
    Vs.push_back(std::move(V));
    offset += nv;
  }
  if (Vs.empty()) throw Error(what + " has no triangle primitives");

  // Stack the primitives.
  Mesh raw;
  raw.V.resize(Eigen::Index(offset), 3);
  Eigen::Index row = 0;
  for (const auto& V : Vs) raw.V.middleRows(row, V.rows()) = V, row += V.rows();
  raw.F.resize(Eigen::Index(tris.size()), 3);
  for (std::size_t f = 0; f < tris.size(); ++f) raw.F.row(Eigen::Index(f)) << tris[f][0], tris[f][1], tris[f][2];
  auto stack = [&](std::vector<Eigen::MatrixXd>& parts, int cols) {
    if (parts.size() == 1) return Eigen::MatrixXd(std::move(parts[0]));  // one primitive: nothing to stack
    Eigen::MatrixXd M(Eigen::Index(offset), cols);
    Eigen::Index r = 0;
    for (const auto& P : parts) M.middleRows(r, P.rows()) = P, r += P.rows();
    return M;
  };
  if (all_uv) {
    raw.TC = stack(UVs, 2);
    raw.TC.col(1) = (1.0 - raw.TC.col(1).array()).matrix();  // glTF v points down; ours up
    raw.FTC = raw.F;
  }
  if (all_colour) raw.VC = stack(Cs, 3);
  const auto names = target_names(gm, ntargets);
  for (std::size_t t = 0; t < ntargets; ++t) {
    std::vector<Eigen::MatrixXd> parts;
    for (auto& D : Ds) parts.push_back(std::move(D[t]));
    raw.targets.push_back({names[t], stack(parts, 3)});
  }

  // Units recorded by facerig: positions are metres in the file.
  double scale = 1.0;
  raw.units = "m";
  if (model.asset.extras.Has("facerig")) {
    const tinygltf::Value& fr = model.asset.extras.Get("facerig");
    if (fr.Has("units") && fr.Get("units").IsString()) {
      const std::string u = fr.Get("units").Get<std::string>();
      try {
        scale = 1.0 / metres_per_unit(u);
      } catch (const Error& e) {
        throw Error(source + ": asset.extras.facerig.units: " + e.what());
      }
      raw.units = u;
    }
  }
  raw.V *= scale;
  for (auto& t : raw.targets) t.D *= scale;

  Mesh mesh;
  if (all_ids && !IDs.empty()) {
    // Written by facerig with seams split: merge the copies back into one vertex each.
    const Eigen::MatrixXd ids = stack(IDs, 1);
    // allFinite first: minCoeff/maxCoeff do not see a NaN reliably, and NaN has no index.
    if (!ids.allFinite()) throw Error(what + ": _VERTEX_ID holds a value that is not finite");
    const double max_id = ids.maxCoeff();
    if (!(ids.minCoeff() >= 0 && max_id < double(offset)))
      throw Error(what + ": _VERTEX_ID values out of range");
    const auto n = Eigen::Index(max_id) + 1;
    mesh.V = Eigen::MatrixXd::Zero(n, 3);
    std::vector<bool> seen(std::size_t(n), false);
    if (all_colour) mesh.VC = Eigen::MatrixXd::Zero(n, 3);
    for (auto& t : raw.targets) mesh.targets.push_back({t.name, Eigen::MatrixXd::Zero(n, 3)});
    for (Eigen::Index i = 0; i < ids.rows(); ++i) {
      const auto v = Eigen::Index(ids(i, 0));
      if (double(v) != ids(i, 0)) throw Error(what + ": _VERTEX_ID holds a non-integer");
      seen[std::size_t(v)] = true;
      mesh.V.row(v) = raw.V.row(i);
      if (all_colour) mesh.VC.row(v) = raw.VC.row(i);
      for (std::size_t t = 0; t < raw.targets.size(); ++t) mesh.targets[t].D.row(v) = raw.targets[t].D.row(i);
    }
    if (std::find(seen.begin(), seen.end(), false) != seen.end())
      throw Error(what + ": _VERTEX_ID skips vertex ids");
    mesh.F.resize(raw.F.rows(), 3);
    for (Eigen::Index f = 0; f < raw.F.rows(); ++f)
      for (int c = 0; c < 3; ++c) mesh.F(f, c) = int(ids(raw.F(f, c), 0));
    if (all_uv) mesh.TC = raw.TC, mesh.FTC = raw.F;
    mesh.units = raw.units;
  } else {
    mesh = std::move(raw);
  }

  if (!options.morph_target.empty()) {
    auto it = std::find_if(mesh.targets.begin(), mesh.targets.end(),
                           [&](const MorphTarget& t) { return t.name == options.morph_target; });
    if (it == mesh.targets.end()) {
      std::string list;
      for (const auto& t : mesh.targets) list += (list.empty() ? "" : ", ") + t.name;
      throw Error(what + " has no morph target '" + options.morph_target + "'" +
                  (list.empty() ? " (it has none)" : " (targets: " + list + ")"));
    }
    mesh.V += it->D;
  }

  // Base-colour texture.
  if (options.load_texture && textured_material >= 0) {
    const auto& pbr = model.materials[textured_material].pbrMetallicRoughness;
    const int tex = pbr.baseColorTexture.index;
    if (tex >= 0 && tex < int(model.textures.size())) {
      const int src = model.textures[tex].source;
      if (src >= 0 && src < int(model.images.size())) {
        const tinygltf::Image& img = model.images[src];
        const std::size_t expect = std::size_t(std::max(img.width, 0)) * std::max(img.height, 0) *
                                   std::max(img.component, 0);
        if (img.bits == 8 && img.width > 0 && img.height > 0 && img.component >= 1 &&
            img.component <= 4 && img.image.size() == expect) {
          mesh.texture.width = img.width;
          mesh.texture.height = img.height;
          mesh.texture.channels = img.component;
          mesh.texture.pixels = img.image;
          mesh.texture_name = img.name.empty() ? img.uri : img.name;
        } else {
          spdlog::warn("{}: base-colour image {} could not be decoded; no texture", source, src);
        }
      }
    }
  }
  validate_mesh(mesh, source);
  return mesh;
}

// GLB container check before tinygltf sees the bytes: the header and chunk lengths must
// agree with the data, so a truncated file gets a plain message.
void check_glb_container(std::string_view bytes, const std::string& source) {
  auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  if (bytes.size() < 20) throw Error(source + ": too short to be a GLB file (truncated?)");
  if (bytes.substr(0, 4) != "glTF") throw Error(source + ": not a GLB file (no 'glTF' magic)");
  if (u32(4) != 2) throw Error(source + ": GLB version " + std::to_string(u32(4)) + " (only 2 is read)");
  if (u32(8) > bytes.size()) throw Error(source + ": GLB header says " + std::to_string(u32(8)) +
                                         " bytes, the file has " + std::to_string(bytes.size()) + " (truncated?)");
  std::size_t at = 12;
  bool first = true;
  while (at + 8 <= std::size_t(u32(8))) {
    const std::size_t len = u32(at), type = u32(at + 4);
    if (first && type != 0x4E4F534A) throw Error(source + ": GLB does not start with a JSON chunk");
    if (len > std::size_t(u32(8)) - at - 8) throw Error(source + ": GLB chunk runs past the end of the file (truncated?)");
    at += 8 + len;
    first = false;
  }
  if (first) throw Error(source + ": GLB has no JSON chunk");
}

// What decode_gltf_image needs: whether to decode, and the model being loaded.
struct ImageLoad {
  bool load_texture = true;
  const tinygltf::Model* model = nullptr;
};

// Images through our own decoder: keeps the channel count (tinygltf's forces RGBA) and
// lets a caller that wants no texture skip decoding.
bool decode_gltf_image(tinygltf::Image* image, const int, std::string* err, std::string*, int, int,
                       const unsigned char* bytes, int size, void* user) {
  const ImageLoad& load = *static_cast<const ImageLoad*>(user);
  if (!load.load_texture) return true;  // textures not wanted
  try {
    // tinygltf hands over a buffer view's bytes without checking the view lies inside its buffer.
    if (image->bufferView >= 0 && size > 0) {
      std::size_t stride = 0;
      view_data(*load.model, image->bufferView, 0, 1, std::size_t(size), stride, "embedded image");
    }
    // decode_image refuses images over 16384 a side before decoding them.
    const Image img = decode_image(bytes, std::size_t(std::max(size, 0)), "embedded image");
    image->width = img.width;
    image->height = img.height;
    image->component = img.channels;
    image->bits = 8;
    image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    image->image = img.pixels;
  } catch (const Error& e) {
    // An undecodable texture should not make the geometry unreadable.
    if (err) *err += std::string(e.what()) + "\n";
    image->image.clear();
    return true;
  }
  return true;
}

// Bytes parsed from memory have no folder: they may not open files named by their URIs
// (a GLB naming /etc/passwd would have it read).
bool no_file_exists(const std::string&, void*) { return false; }
std::string keep_path(const std::string& path, void*) { return path; }
bool no_file_read(std::vector<unsigned char>*, std::string* err, const std::string& path, void*) {
  if (err) *err += "external file '" + path + "' not read (bytes parsed from memory)\n";
  return false;
}
bool no_file_write(std::string*, const std::string&, const std::vector<unsigned char>&, void*) { return false; }

tinygltf::Model load_model(std::string_view bytes, const std::string& source, bool binary,
                           const std::string& base_dir, bool load_texture) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  if (base_dir.empty()) loader.SetFsCallbacks({no_file_exists, keep_path, no_file_read, no_file_write, nullptr});
  ImageLoad image_load{load_texture, &model};
  loader.SetImageLoader(decode_gltf_image, &image_load);
  std::string err, warn;
  bool ok = false;
  if (binary) {
    check_glb_container(bytes, source);
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn,
                                     reinterpret_cast<const unsigned char*>(bytes.data()),
                                     static_cast<unsigned>(bytes.size()), base_dir);
  } else {
    ok = loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                    static_cast<unsigned>(bytes.size()), base_dir);
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    throw Error(source + ": not a readable glTF file (" + (err.empty() ? "parse error" : err) + ")");
  }
  if (!warn.empty()) spdlog::debug("{}: {}", source, warn);
  return model;
}

}  // namespace

Mesh parse_glb(std::string_view bytes, const std::string& source, const ReadOptions& options) {
  const tinygltf::Model model = load_model(bytes, source, true, "", options.load_texture);
  return mesh_from_model(model, source, options);
}

Mesh read_gltf(const fs::path& path, const ReadOptions& options) {
  const std::string bytes = read_file(path);
  const bool binary = extension_of(path) == ".glb" || bytes.substr(0, 4) == "glTF";
  const tinygltf::Model model =
      load_model(bytes, path.string(), binary, path.parent_path().string(), options.load_texture);
  return mesh_from_model(model, path.string(), options);
}

namespace {
bool is_binary(const fs::path& path, const std::string& bytes) {
  return extension_of(path) == ".glb" || bytes.substr(0, 4) == "glTF";
}

// asset.extras.facerig of a glTF file's bytes ({} when absent), parsed from its JSON as written.
nlohmann::json facerig_extras_of(const std::string& bytes, bool binary, const fs::path& path) {
  std::string_view json_text = bytes;
  if (binary) {
    check_glb_container(bytes, path.string());
    std::uint32_t len;
    std::memcpy(&len, bytes.data() + 12, 4);
    json_text = std::string_view(bytes).substr(20, len);
  }
  const auto doc = nlohmann::json::parse(json_text, nullptr, false);
  if (doc.is_discarded()) throw file_error(path, "its glTF JSON cannot be parsed");
  if (doc.contains("asset") && doc["asset"].contains("extras") && doc["asset"]["extras"].contains("facerig"))
    return doc["asset"]["extras"]["facerig"];
  return nlohmann::json::object();
}

std::optional<MorphAnimation> animation_of(const tinygltf::Model& model, const fs::path& path) {
  for (const auto& anim : model.animations)
    for (const auto& ch : anim.channels) {
      if (ch.target_path != "weights") continue;
      if (ch.sampler < 0 || ch.sampler >= int(anim.samplers.size()))
        throw file_error(path, "animation \"" + anim.name + "\" names a sampler it lacks");
      const auto& sm = anim.samplers[std::size_t(ch.sampler)];
      const std::string what = path.string() + ": animation \"" + anim.name + "\"";
      const Eigen::MatrixXd t = read_accessor(model, sm.input, 1, what + " times");
      const Eigen::MatrixXd w = read_accessor(model, sm.output, 1, what + " weights");
      const bool cubic = sm.interpolation == "CUBICSPLINE";
      const Eigen::Index frames = t.rows(), per = cubic ? 3 : 1;
      if (frames == 0 || w.rows() % (frames * per) != 0)
        throw file_error(path, "animation \"" + anim.name + "\" has " + std::to_string(w.rows()) +
                                   " weights for " + std::to_string(frames) + " times");
      const Eigen::Index targets = w.rows() / (frames * per);
      MorphAnimation a;
      a.name = anim.name;
      a.weights.resize(frames, targets);
      for (Eigen::Index f = 0; f < frames; ++f) {
        if (!std::isfinite(t(f, 0)) || (f > 0 && t(f, 0) < t(f - 1, 0)))
          throw file_error(path, "animation \"" + anim.name + "\" times are not increasing at key " + std::to_string(f));
        a.times.push_back(t(f, 0));
        for (Eigen::Index k = 0; k < targets; ++k) a.weights(f, k) = w((f * per + (cubic ? 1 : 0)) * targets + k, 0);
      }
      return a;
    }
  return std::nullopt;
}
}  // namespace

nlohmann::json read_gltf_facerig_extras(const fs::path& path) {
  const std::string bytes = read_file(path);
  return facerig_extras_of(bytes, is_binary(path, bytes), path);
}

std::optional<MorphAnimation> read_gltf_animation(const fs::path& path) {
  const std::string bytes = read_file(path);
  const tinygltf::Model model = load_model(bytes, path.string(), is_binary(path, bytes), path.parent_path().string(), false);
  return animation_of(model, path);
}

GltfFile read_gltf_file(const fs::path& path, const ReadOptions& options) {
  const std::string bytes = read_file(path);
  const bool binary = is_binary(path, bytes);
  GltfFile file;
  const tinygltf::Model model = load_model(bytes, path.string(), binary, path.parent_path().string(), options.load_texture);
  file.mesh = mesh_from_model(model, path.string(), options);
  file.facerig_extras = facerig_extras_of(bytes, binary, path);
  file.animation = animation_of(model, path);
  return file;
}

// ---------------------------------------------------------------- writing

namespace {

tinygltf::Value to_value(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return tinygltf::Value();
    case nlohmann::json::value_t::boolean: return tinygltf::Value(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned: return tinygltf::Value(j.get<int>());
    case nlohmann::json::value_t::number_float: return tinygltf::Value(j.get<double>());
    case nlohmann::json::value_t::string: return tinygltf::Value(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      tinygltf::Value::Array a;
      for (const auto& e : j) a.push_back(to_value(e));
      return tinygltf::Value(std::move(a));
    }
    case nlohmann::json::value_t::object: {
      tinygltf::Value::Object o;
      for (auto it = j.begin(); it != j.end(); ++it) o[it.key()] = to_value(it.value());
      return tinygltf::Value(std::move(o));
    }
    default: return tinygltf::Value();
  }
}

struct GlbBuilder {
  tinygltf::Model model;
  std::vector<unsigned char>& data() { return model.buffers[0].data; }

  GlbBuilder() { model.buffers.emplace_back(); }

  int add_view(const void* bytes, std::size_t size, int target) {
    while (data().size() % 4) data().push_back(0);  // 4-byte alignment for every view
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = data().size();
    view.byteLength = size;
    view.target = target;
    const auto* b = static_cast<const unsigned char*>(bytes);
    data().insert(data().end(), b, b + size);
    model.bufferViews.push_back(view);
    return int(model.bufferViews.size() - 1);
  }

  // A float accessor with exact min/max (the validator compares them with the data).
  int add_floats(const std::vector<float>& values, int ncomp, int type, bool minmax, int target) {
    tinygltf::Accessor a;
    a.bufferView = add_view(values.data(), values.size() * sizeof(float), target);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.count = values.size() / ncomp;
    a.type = type;
    if (minmax) {
      a.minValues.assign(ncomp, std::numeric_limits<double>::infinity());
      a.maxValues.assign(ncomp, -std::numeric_limits<double>::infinity());
      for (std::size_t i = 0; i < values.size(); ++i) {
        a.minValues[i % ncomp] = std::min<double>(a.minValues[i % ncomp], values[i]);
        a.maxValues[i % ncomp] = std::max<double>(a.maxValues[i % ncomp], values[i]);
      }
    }
    model.accessors.push_back(a);
    return int(model.accessors.size() - 1);
  }
};

}  // namespace

std::string encode_glb(const Mesh& mesh, const nlohmann::json& facerig_extras, const MorphAnimation* animation) {
  validate_mesh(mesh, "mesh to write");
  const std::string units = mesh.units.empty() ? "m" : mesh.units;
  const double to_m = metres_per_unit(units);

  // glTF stores one UV per vertex: split vertices whose corners disagree on their UV.
  std::vector<int> source_vertex;  // glTF vertex -> mesh vertex
  std::vector<int> source_uv;      // glTF vertex -> TC row (or -1)
  Eigen::MatrixXi F(mesh.F.rows(), 3);
  const bool uv = mesh.has_uv();
  const bool split = uv && !mesh.has_per_vertex_uv();
  if (!split) {
    source_vertex.resize(std::size_t(mesh.V.rows()));
    for (std::size_t i = 0; i < source_vertex.size(); ++i) source_vertex[i] = int(i);
    source_uv = source_vertex;
    F = mesh.F;
  } else {
    std::map<std::pair<int, int>, int> key;
    // Vertices keep their ids where possible: the first use of each vertex stays at its index.
    source_vertex.resize(std::size_t(mesh.V.rows()), -1);
    source_uv.resize(std::size_t(mesh.V.rows()), -1);
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) source_vertex[std::size_t(v)] = int(v);
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
      for (int c = 0; c < 3; ++c) {
        const int v = mesh.F(f, c), t = mesh.FTC(f, c);
        int& slot = source_uv[std::size_t(v)];
        if (slot < 0 || slot == t) {
          slot = t;
          F(f, c) = v;
          continue;
        }
        auto [it, inserted] = key.try_emplace({v, t}, int(source_vertex.size()));
        if (inserted) source_vertex.push_back(v), source_uv.push_back(t);
        F(f, c) = it->second;
      }
    for (auto& t : source_uv)
      if (t < 0) t = 0;  // unused vertices: any coordinate
  }
  const std::size_t n = source_vertex.size();

  GlbBuilder b;
  auto& model = b.model;
  model.asset.version = "2.0";
  model.asset.generator = "facerig " FACERIG_VERSION;
  nlohmann::json fr = facerig_extras.is_object() ? facerig_extras : nlohmann::json::object();
  fr["units"] = units;
  model.asset.extras = tinygltf::Value(tinygltf::Value::Object{{"facerig", to_value(fr)}});

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  std::vector<float> pos(n * 3), nor(n * 3);
  const Eigen::MatrixXd N = vertex_normals(mesh.V, mesh.F);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      pos[3 * i + k] = static_cast<float>(mesh.V(source_vertex[i], k) * to_m);
      nor[3 * i + k] = static_cast<float>(N(source_vertex[i], k));
    }
  // Unused vertices have no normal; the validator wants unit normals.
  for (std::size_t i = 0; i < n; ++i)
    if (nor[3 * i] == 0 && nor[3 * i + 1] == 0 && nor[3 * i + 2] == 0) nor[3 * i + 2] = 1;
  prim.attributes["POSITION"] = b.add_floats(pos, 3, TINYGLTF_TYPE_VEC3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["NORMAL"] = b.add_floats(nor, 3, TINYGLTF_TYPE_VEC3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  if (uv) {
    std::vector<float> tc(n * 2);
    for (std::size_t i = 0; i < n; ++i) {
      tc[2 * i] = static_cast<float>(mesh.TC(source_uv[i], 0));
      tc[2 * i + 1] = static_cast<float>(1.0 - mesh.TC(source_uv[i], 1));
    }
    prim.attributes["TEXCOORD_0"] = b.add_floats(tc, 2, TINYGLTF_TYPE_VEC2, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  }
  if (mesh.VC.rows() == mesh.V.rows()) {
    std::vector<float> col(n * 3);
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k)
        col[3 * i + k] = static_cast<float>(std::clamp(mesh.VC(source_vertex[i], k), 0.0, 1.0));
    prim.attributes["COLOR_0"] = b.add_floats(col, 3, TINYGLTF_TYPE_VEC3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  }
  if (split) {
    std::vector<float> ids(n);
    for (std::size_t i = 0; i < n; ++i) ids[i] = static_cast<float>(source_vertex[i]);
    prim.attributes["_VERTEX_ID"] = b.add_floats(ids, 1, TINYGLTF_TYPE_SCALAR, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  }
  {
    std::vector<std::uint32_t> idx(std::size_t(F.size()));
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int c = 0; c < 3; ++c) idx[std::size_t(3 * f + c)] = std::uint32_t(F(f, c));
    tinygltf::Accessor a;
    a.bufferView = b.add_view(idx.data(), idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    a.count = idx.size();
    a.type = TINYGLTF_TYPE_SCALAR;
    model.accessors.push_back(a);
    prim.indices = int(model.accessors.size() - 1);
  }
  tinygltf::Mesh gm;
  gm.name = "face";
  tinygltf::Value::Array names;
  for (const MorphTarget& t : mesh.targets) {
    std::vector<float> d(n * 3);
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) d[3 * i + k] = static_cast<float>(t.D(source_vertex[i], k) * to_m);
    prim.targets.push_back({{"POSITION", b.add_floats(d, 3, TINYGLTF_TYPE_VEC3, true, TINYGLTF_TARGET_ARRAY_BUFFER)}});
    names.emplace_back(t.name);
    gm.weights.push_back(0.0);
  }
  if (!mesh.targets.empty()) gm.extras = tinygltf::Value(tinygltf::Value::Object{{"targetNames", tinygltf::Value(names)}});

  tinygltf::Material mat;
  mat.name = "skin";
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 0.8;
  mat.doubleSided = true;  // scans are open surfaces
  if (!mesh.texture.empty() && uv) {
    const std::vector<std::uint8_t> png = encode_png(mesh.texture);
    tinygltf::Image img;
    img.name = "texture";
    img.mimeType = "image/png";
    img.bufferView = b.add_view(png.data(), png.size(), 0);
    model.bufferViews.back().target = 0;
    model.images.push_back(img);
    tinygltf::Sampler s;
    s.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    s.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    s.wrapS = s.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    model.samplers.push_back(s);
    tinygltf::Texture tex;
    tex.source = 0;
    tex.sampler = 0;
    model.textures.push_back(tex);
    mat.pbrMetallicRoughness.baseColorTexture.index = 0;
  }
  model.materials.push_back(mat);
  prim.material = 0;
  gm.primitives.push_back(prim);
  model.meshes.push_back(gm);
  tinygltf::Node node;
  node.name = "face";
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  if (animation) {
    const std::size_t frames = animation->times.size(), k = mesh.targets.size();
    if (frames == 0 || std::size_t(animation->weights.rows()) != frames || std::size_t(animation->weights.cols()) != k)
      throw Error("animation: " + std::to_string(animation->weights.rows()) + " by " +
                  std::to_string(animation->weights.cols()) + " weights for " + std::to_string(frames) + " times and " +
                  std::to_string(k) + " morph targets");
    for (std::size_t i = 1; i < frames; ++i)
      if (!(animation->times[i] > animation->times[i - 1])) throw Error("animation: times must increase");
    std::vector<float> times(frames), weights(frames * k);
    for (std::size_t i = 0; i < frames; ++i) {
      times[i] = static_cast<float>(animation->times[i]);
      for (std::size_t j = 0; j < k; ++j)
        weights[i * k + j] = static_cast<float>(animation->weights(Eigen::Index(i), Eigen::Index(j)));
    }
    tinygltf::AnimationSampler sampler;
    sampler.input = b.add_floats(times, 1, TINYGLTF_TYPE_SCALAR, true, 0);  // input needs min/max
    sampler.output = b.add_floats(weights, 1, TINYGLTF_TYPE_SCALAR, false, 0);
    sampler.interpolation = "LINEAR";
    tinygltf::AnimationChannel channel;
    channel.sampler = 0;
    channel.target_node = 0;
    channel.target_path = "weights";
    tinygltf::Animation anim;
    anim.name = animation->name;
    anim.samplers.push_back(sampler);
    anim.channels.push_back(channel);
    model.animations.push_back(anim);
    while (b.data().size() % 4) b.data().push_back(0);
  }
  while (b.data().size() % 4) b.data().push_back(0);
  model.buffers[0].name = "";

  tinygltf::TinyGLTF writer;
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&model, out, false, true)) throw Error("GLB encoding failed");
  return out.str();
}

void write_glb(const fs::path& path, const Mesh& mesh, const nlohmann::json& facerig_extras,
               const MorphAnimation* animation) {
  std::string bytes;
  try {
    bytes = encode_glb(mesh, facerig_extras, animation);
  } catch (const Error& e) {
    throw file_error(path, e.what());
  }
  write_file_atomically(path, bytes);
}

}  // namespace facerig::io
