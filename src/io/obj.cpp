#include "io/obj.h"

#include <tiny_obj_loader.h>

#include <fstream>
#include <spdlog/spdlog.h>
#include <sstream>

#include "core/error.h"
#include "core/files.h"
#include "core/text.h"

namespace facerig::io {
namespace fs = std::filesystem;

namespace {

// Empty material source for OBJ text parsed from memory.
struct NoMaterials : tinyobj::MaterialReader {
  bool operator()(const std::string&, std::vector<tinyobj::material_t>*,
                  std::map<std::string, int>*, std::string*, std::string*) override {
    return true;
  }
};

// tinyobjloader casts the joint ids of `vw` lines (its skin-weight extension, unused here)
// to int unchecked, undefined behaviour for 1e308: such lines become comments before it reads.
void drop_skin_weights(std::string& out) {
  for (std::size_t at = 0; at < out.size();) {
    std::size_t end = out.find_first_of("\r\n", at);
    if (end == std::string::npos) end = out.size();
    const std::size_t t = out.find_first_not_of(" \t", at);
    if (t < end && end - t > 2 && out[t] == 'v' && out[t + 1] == 'w' &&
        (out[t + 2] == ' ' || out[t + 2] == '\t'))
      out[t] = '#';
    at = end + 1;
  }
}

// An istream over bytes already in memory: tinyobjloader reads a stream, and copying a
// 10 MB scan into an istringstream costs more than parsing it.
struct MemoryStream : std::streambuf {
  explicit MemoryStream(std::string& bytes) { setg(bytes.data(), bytes.data(), bytes.data() + bytes.size()); }
};

// The units facerig's writer records ("# units mm" among the comments that open the file);
// "" when the file does not say. An unknown unit is an error naming the file.
std::string obj_units(std::string_view bytes, const std::string& source) {
  for (std::size_t at = 0; at < bytes.size();) {
    std::size_t end = bytes.find_first_of("\r\n", at);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view line = bytes.substr(at, end - at);
    at = end + 1;
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    if (line.empty()) continue;
    if (line.front() != '#') break;  // the opening comments are over
    constexpr std::string_view key = "# units ";
    if (line.substr(0, key.size()) != key) continue;
    std::string_view u = line.substr(key.size());
    while (!u.empty() && (u.back() == ' ' || u.back() == '\t')) u.remove_suffix(1);
    const std::string units(u);
    try {
      metres_per_unit(units);
    } catch (const Error& e) {
      throw Error(source + ": '# units " + units + "': " + e.what());
    }
    return units;
  }
  return {};
}

Mesh parse_obj_stream(std::istream& in, tinyobj::MaterialReader& materials,
                      const std::string& source, std::string* texture_name) {
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> mats;
  std::string warn, err;
  // default_vcols_fallback=false: colours only where the file has them.
  const bool ok = tinyobj::LoadObj(&attrib, &shapes, &mats, &warn, &err, &in, &materials,
                                   /*triangulate=*/true, /*default_vcols_fallback=*/false);
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    throw Error(source + ": not a readable OBJ (" + (err.empty() ? "parse error" : err) + ")");
  }
  if (!warn.empty()) spdlog::debug("{}: {}", source, warn);

  Mesh mesh;
  const auto nv = static_cast<Eigen::Index>(attrib.vertices.size() / 3);
  mesh.V.resize(nv, 3);
  for (Eigen::Index i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) mesh.V(i, k) = attrib.vertices[3 * i + k];
  if (attrib.colors.size() == attrib.vertices.size() && nv > 0) {
    mesh.VC.resize(nv, 3);
    for (Eigen::Index i = 0; i < nv; ++i)
      for (int k = 0; k < 3; ++k) mesh.VC(i, k) = attrib.colors[3 * i + k];
  }

  std::size_t nf = 0;
  bool any_uv = false, all_uv = true;
  for (const auto& s : shapes) {
    nf += s.mesh.num_face_vertices.size();
    for (const auto& idx : s.mesh.indices) {
      if (idx.texcoord_index >= 0)
        any_uv = true;
      else
        all_uv = false;
    }
  }
  mesh.F.resize(static_cast<Eigen::Index>(nf), 3);
  const auto ntc = static_cast<Eigen::Index>(attrib.texcoords.size() / 2);
  // Else FTC would index an empty TC, which validate_mesh does not look at.
  if (any_uv && ntc == 0)
    throw Error(source + ": faces name texture coordinates but the file has no 'vt' lines");
  if (any_uv) {
    // Corners without a coordinate get one extra (0,0) entry, so FTC stays complete.
    mesh.TC.resize(ntc + (all_uv ? 0 : 1), 2);
    for (Eigen::Index i = 0; i < ntc; ++i)
      mesh.TC.row(i) << attrib.texcoords[2 * i], attrib.texcoords[2 * i + 1];
    if (!all_uv) mesh.TC.row(ntc).setZero();
    mesh.FTC.resize(static_cast<Eigen::Index>(nf), 3);
  }
  Eigen::Index f = 0;
  for (const auto& s : shapes) {
    std::size_t offset = 0;
    for (std::size_t j = 0; j < s.mesh.num_face_vertices.size(); ++j) {
      const int n = s.mesh.num_face_vertices[j];
      if (n != 3) throw Error(source + ": face " + std::to_string(f) + " has " + std::to_string(n) +
                              " corners after triangulation");
      for (int c = 0; c < 3; ++c) {
        const auto& idx = s.mesh.indices[offset + c];
        mesh.F(f, c) = idx.vertex_index;
        if (any_uv) mesh.FTC(f, c) = idx.texcoord_index >= 0 ? idx.texcoord_index : int(ntc);
      }
      offset += 3;
      ++f;
    }
  }
  if (texture_name) {
    texture_name->clear();
    for (const auto& m : mats)
      if (!m.diffuse_texname.empty()) {
        *texture_name = m.diffuse_texname;
        break;
      }
  }
  validate_mesh(mesh, source);
  return mesh;
}

}  // namespace

Mesh parse_obj(std::string_view text, const std::string& source) {
  std::string bytes(text);
  drop_skin_weights(bytes);
  MemoryStream buffer(bytes);
  std::istream in(&buffer);
  NoMaterials none;
  std::string texture;
  Mesh mesh = parse_obj_stream(in, none, source, &texture);
  mesh.texture_name = texture;
  mesh.units = obj_units(text, source);
  return mesh;
}

Mesh read_obj(const fs::path& path, bool load_texture) {
  std::string bytes = read_file(path);
  drop_skin_weights(bytes);
  MemoryStream buffer(bytes);
  std::istream in(&buffer);
  std::string base = path.parent_path().string();
  if (!base.empty()) base += "/";
  tinyobj::MaterialFileReader materials(base);
  std::string texture;
  Mesh mesh = parse_obj_stream(in, materials, path.string(), &texture);
  mesh.texture_name = texture;
  mesh.units = obj_units(bytes, path.string());
  if (load_texture && !texture.empty()) {
    const fs::path tex = path.parent_path() / texture;
    std::error_code ec;
    if (fs::exists(tex, ec))
      mesh.texture = read_image(tex);
    else
      spdlog::warn("{}: texture '{}' named by its material is missing", path.string(), texture);
  }
  return mesh;
}

std::vector<fs::path> write_obj(const fs::path& path, const Mesh& mesh) {
  validate_mesh(mesh, path.string());
  std::vector<fs::path> written;
  const bool textured = !mesh.texture.empty();
  const fs::path mtl = fs::path(path).replace_extension(".mtl");
  const fs::path png = fs::path(path).replace_extension(".png");
  try {
    if (textured) {
      write_image(png, mesh.texture);
      written.push_back(png);
      const std::string mtl_text = "# facerig\nnewmtl face\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd " +
                                   png.filename().string() + "\n";
      write_file_atomically(mtl, mtl_text);
      written.push_back(mtl);
    }
    std::string out;
    out.reserve(std::size_t(mesh.V.rows()) * 40 + std::size_t(mesh.F.rows()) * 30);
    out += "# facerig " FACERIG_VERSION "\n";
    if (!mesh.units.empty()) out += "# units " + mesh.units + "\n";
    if (textured) out += "mtllib " + mtl.filename().string() + "\n";
    const bool colours = mesh.VC.rows() == mesh.V.rows();
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
      out += "v";
      for (int k = 0; k < 3; ++k) out += ' ', append_number(out, mesh.V(i, k));
      if (colours)
        for (int k = 0; k < 3; ++k) out += ' ', append_number(out, mesh.VC(i, k));
      out += '\n';
    }
    for (Eigen::Index i = 0; i < mesh.TC.rows(); ++i) {
      out += "vt ";
      append_number(out, mesh.TC(i, 0));
      out += ' ';
      append_number(out, mesh.TC(i, 1));
      out += '\n';
    }
    if (textured) out += "usemtl face\n";
    const bool uv = mesh.has_uv();
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      out += "f";
      for (int c = 0; c < 3; ++c) {
        out += ' ';
        append_number(out, mesh.F(f, c) + 1);
        if (uv) out += '/', append_number(out, mesh.FTC(f, c) + 1);
      }
      out += '\n';
    }
    write_file_atomically(path, out);
    written.push_back(path);
  } catch (...) {
    std::error_code ec;
    for (const auto& p : written) fs::remove(p, ec);
    throw;
  }
  return written;
}

}  // namespace facerig::io
