#include "io/ply.h"

#include <bit>
#include <cstring>
#include <spdlog/spdlog.h>

#include "core/error.h"
#include "core/files.h"
#include "core/text.h"

namespace facerig::io {
namespace fs = std::filesystem;

namespace {

enum class Type { i8, u8, i16, u16, i32, u32, f32, f64 };

bool parse_type(std::string_view name, Type& t) {
  static const std::pair<const char*, Type> names[] = {
      {"char", Type::i8},    {"int8", Type::i8},     {"uchar", Type::u8},   {"uint8", Type::u8},
      {"short", Type::i16},  {"int16", Type::i16},   {"ushort", Type::u16}, {"uint16", Type::u16},
      {"int", Type::i32},    {"int32", Type::i32},   {"uint", Type::u32},   {"uint32", Type::u32},
      {"float", Type::f32},  {"float32", Type::f32}, {"double", Type::f64}, {"float64", Type::f64}};
  for (auto& [n, ty] : names)
    if (name == n) {
      t = ty;
      return true;
    }
  return false;
}

std::size_t size_of(Type t) {
  switch (t) {
    case Type::i8: case Type::u8: return 1;
    case Type::i16: case Type::u16: return 2;
    case Type::i32: case Type::u32: case Type::f32: return 4;
    case Type::f64: return 8;
  }
  return 1;
}

struct Property {
  std::string name;
  Type type = Type::f32;
  bool is_list = false;
  Type count_type = Type::u8;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> properties;
};

enum class Format { ascii, binary_le, binary_be };

// Reads values one at a time from the body, in either encoding, with bounds checks.
class BodyReader {
 public:
  BodyReader(std::string_view body, Format format, const std::string& source)
      : body_(body), format_(format), source_(source) {}

  double read(Type t, const char* what) {
    if (format_ == Format::ascii) return read_ascii(what);
    const std::size_t n = size_of(t);
    if (pos_ + n > body_.size()) throw Error(source_ + ": file ends inside " + what + " (truncated?)");
    unsigned char b[8];
    std::memcpy(b, body_.data() + pos_, n);
    pos_ += n;
    const bool swap = (format_ == Format::binary_be) == (std::endian::native == std::endian::little);
    if (swap) std::reverse(b, b + n);
    switch (t) {
      case Type::i8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
      case Type::u8: return b[0];
      case Type::i16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
      case Type::u16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
      case Type::i32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
      case Type::u32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
      case Type::f32: { float v; std::memcpy(&v, b, 4); return v; }
      case Type::f64: { double v; std::memcpy(&v, b, 8); return v; }
    }
    return 0;
  }
  std::size_t remaining() const { return body_.size() - pos_; }

 private:
  double read_ascii(const char* what) {
    while (pos_ < body_.size() && std::isspace(static_cast<unsigned char>(body_[pos_]))) ++pos_;
    std::size_t end = pos_;
    while (end < body_.size() && !std::isspace(static_cast<unsigned char>(body_[end]))) ++end;
    if (end == pos_) throw Error(source_ + ": file ends inside " + what + " (truncated?)");
    double v = 0;
    if (!parse_number(body_.substr(pos_, end - pos_), v))
      throw Error(source_ + ": '" + std::string(body_.substr(pos_, std::min<std::size_t>(end - pos_, 20))) +
                  "' in " + what + " is not a number");
    pos_ = end;
    return v;
  }
  std::string_view body_;
  Format format_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    std::size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

int find_property(const Element& e, std::initializer_list<const char*> names) {
  for (const char* n : names)
    for (std::size_t i = 0; i < e.properties.size(); ++i)
      if (e.properties[i].name == n) return static_cast<int>(i);
  return -1;
}

}  // namespace

Mesh parse_ply(std::string_view bytes, const std::string& source) {
  // ---- header
  std::size_t pos = 0;
  auto next_line = [&](std::string_view& line) {
    if (pos >= bytes.size()) return false;
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = end + 1;
    return true;
  };
  std::string_view line;
  if (!next_line(line) || line != "ply") throw Error(source + ": not a PLY file (no 'ply' magic)");
  Format format = Format::ascii;
  bool have_format = false, have_end = false;
  std::vector<Element> elements;
  std::string texture_name, units;
  while (next_line(line)) {
    const auto w = split_words(line);
    if (w.empty()) continue;
    if (w[0] == "end_header") {
      have_end = true;
      break;
    }
    if (w[0] == "comment" || w[0] == "obj_info") {
      if (w.size() >= 3 && w[0] == "comment" && (w[1] == "TextureFile" || w[1] == "texturefile")) {
        const std::size_t at = line.find(w[1]) + w[1].size();
        std::string_view rest = line.substr(at);
        while (!rest.empty() && std::isspace(static_cast<unsigned char>(rest.front()))) rest.remove_prefix(1);
        texture_name = std::string(rest);
      }
      if (w.size() == 3 && w[0] == "comment" && w[1] == "units") {  // facerig's writer records the units
        units = std::string(w[2]);
        try {
          metres_per_unit(units);
        } catch (const Error& e) {
          throw Error(source + ": 'comment units " + units + "': " + e.what());
        }
      }
      continue;
    }
    if (w[0] == "format") {
      if (w.size() < 2) throw Error(source + ": PLY format line is incomplete");
      if (w[1] == "ascii") format = Format::ascii;
      else if (w[1] == "binary_little_endian") format = Format::binary_le;
      else if (w[1] == "binary_big_endian") format = Format::binary_be;
      else throw Error(source + ": unknown PLY format '" + std::string(w[1]) + "'");
      have_format = true;
    } else if (w[0] == "element") {
      std::size_t count = 0;
      if (w.size() != 3 || !parse_number(w[2], count))
        throw Error(source + ": bad element line '" + std::string(line) + "'");
      elements.push_back({std::string(w[1]), count, {}});
    } else if (w[0] == "property") {
      if (elements.empty()) throw Error(source + ": property before any element");
      Property p;
      if (w.size() == 5 && w[1] == "list") {
        p.is_list = true;
        if (!parse_type(w[2], p.count_type) || !parse_type(w[3], p.type))
          throw Error(source + ": bad property type in '" + std::string(line) + "'");
        p.name = std::string(w[4]);
      } else if (w.size() == 3) {
        if (!parse_type(w[1], p.type))
          throw Error(source + ": bad property type in '" + std::string(line) + "'");
        p.name = std::string(w[2]);
      } else {
        throw Error(source + ": bad property line '" + std::string(line) + "'");
      }
      elements.back().properties.push_back(p);
    } else {
      throw Error(source + ": unexpected PLY header line '" + std::string(line.substr(0, 60)) + "'");
    }
  }
  if (!have_end) throw Error(source + ": PLY header has no end_header (truncated?)");
  if (!have_format) throw Error(source + ": PLY header has no format line");

  // ---- body
  BodyReader body(pos <= bytes.size() ? bytes.substr(pos) : std::string_view(), format, source);
  Mesh mesh;
  std::vector<Eigen::Vector3i> tris, tri_uv;
  std::vector<Eigen::Vector2d> corner_uv;
  bool have_vertices = false;
  for (const Element& e : elements) {
    // Each entry takes at least one byte: refuse counts the file cannot hold before allocating.
    std::size_t min_entry = 0;
    for (const auto& p : e.properties) min_entry += p.is_list ? size_of(p.count_type) : size_of(p.type);
    if (format == Format::ascii) min_entry = e.properties.size() * 2;
    if (min_entry > 0 && e.count > body.remaining() / min_entry)
      throw Error(source + ": element '" + e.name + "' claims " + std::to_string(e.count) +
                  " entries, more than the file holds (truncated?)");
    const std::string what = "element '" + e.name + "'";
    if (e.name == "vertex") {
      have_vertices = true;
      const int ix = find_property(e, {"x"}), iy = find_property(e, {"y"}), iz = find_property(e, {"z"});
      if (ix < 0 || iy < 0 || iz < 0) throw Error(source + ": vertices lack x, y or z");
      const int is = find_property(e, {"s", "u", "texture_u", "texture_s"});
      const int it = find_property(e, {"t", "v", "texture_v", "texture_t"});
      const int ir = find_property(e, {"red", "r"}), ig = find_property(e, {"green", "g"}),
                ib = find_property(e, {"blue", "b"});
      const bool uv = is >= 0 && it >= 0, colour = ir >= 0 && ig >= 0 && ib >= 0;
      const auto n = static_cast<Eigen::Index>(e.count);
      mesh.V.resize(n, 3);
      if (uv) mesh.TC.resize(n, 2);
      if (colour) mesh.VC.resize(n, 3);
      std::vector<double> values(e.properties.size());
      for (Eigen::Index i = 0; i < n; ++i) {
        for (std::size_t k = 0; k < e.properties.size(); ++k) {
          const Property& p = e.properties[k];
          if (p.is_list) {
            const double c = body.read(p.count_type, what.c_str());
            // Negated so that a NaN count (float count type) is refused too.
            if (!(c >= 0 && c <= 1e6)) throw Error(source + ": bad list length in " + what);
            for (int j = 0; j < int(c); ++j) body.read(p.type, what.c_str());
            values[k] = 0;
          } else {
            values[k] = body.read(p.type, what.c_str());
          }
        }
        mesh.V.row(i) << values[ix], values[iy], values[iz];
        if (uv) mesh.TC.row(i) << values[is], values[it];
        if (colour) {
          // Integer colours are 0..255; float colours are already 0..1.
          const double scale = e.properties[ir].type == Type::f32 || e.properties[ir].type == Type::f64 ? 1.0 : 1.0 / 255.0;
          mesh.VC.row(i) << values[ir] * scale, values[ig] * scale, values[ib] * scale;
        }
      }
    } else if (e.name == "face") {
      const int iv = find_property(e, {"vertex_indices", "vertex_index"});
      if (iv < 0 || !e.properties[iv].is_list) throw Error(source + ": faces lack a vertex_indices list");
      const int itc = find_property(e, {"texcoord"});
      std::vector<int> poly;
      std::vector<double> uvs;
      for (std::size_t i = 0; i < e.count; ++i) {
        poly.clear();
        uvs.clear();
        for (std::size_t k = 0; k < e.properties.size(); ++k) {
          const Property& p = e.properties[k];
          if (!p.is_list) {
            body.read(p.type, what.c_str());
            continue;
          }
          const double c = body.read(p.count_type, what.c_str());
          if (!(c >= 0 && c <= 1e6)) throw Error(source + ": face " + std::to_string(i) + " has a bad corner count");
          for (int j = 0; j < int(c); ++j) {
            const double v = body.read(p.type, what.c_str());
            if (int(k) == iv) {
              if (!(v >= 0 && v < 2147483647.0))
                throw Error(source + ": face " + std::to_string(i) + " has vertex index " + std::to_string(v));
              poly.push_back(static_cast<int>(v));
            } else if (int(k) == itc) {
              uvs.push_back(v);
            }
          }
        }
        if (poly.size() < 3) throw Error(source + ": face " + std::to_string(i) + " has fewer than 3 corners");
        const bool face_uv = itc >= 0 && uvs.size() == 2 * poly.size();
        const int base_uv = static_cast<int>(corner_uv.size());
        if (face_uv)
          for (std::size_t j = 0; j < poly.size(); ++j) corner_uv.emplace_back(uvs[2 * j], uvs[2 * j + 1]);
        for (std::size_t j = 1; j + 1 < poly.size(); ++j) {
          tris.emplace_back(poly[0], poly[j], poly[j + 1]);
          if (itc >= 0)
            tri_uv.emplace_back(face_uv ? Eigen::Vector3i(base_uv, base_uv + int(j), base_uv + int(j) + 1)
                                        : Eigen::Vector3i(-1, -1, -1));
        }
      }
    } else if (!e.properties.empty()) {  // without properties it holds no bytes, whatever its count
      for (std::size_t i = 0; i < e.count; ++i)
        for (const Property& p : e.properties) {
          if (!p.is_list) {
            body.read(p.type, what.c_str());
            continue;
          }
          const double c = body.read(p.count_type, what.c_str());
          if (!(c >= 0 && c <= 1e6)) throw Error(source + ": bad list length in " + what);
          for (int j = 0; j < int(c); ++j) body.read(p.type, what.c_str());
        }
    }
  }
  if (!have_vertices) throw Error(source + ": PLY has no vertex element");
  mesh.F.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (std::size_t f = 0; f < tris.size(); ++f) mesh.F.row(Eigen::Index(f)) = tris[f].transpose();
  if (mesh.TC.rows() > 0) {
    mesh.FTC = mesh.F;  // per-vertex s/t
  } else if (!corner_uv.empty()) {
    // Per-corner texcoord lists (MeshLab). Faces without them point at one extra (0,0).
    mesh.TC.resize(static_cast<Eigen::Index>(corner_uv.size()) + 1, 2);
    for (std::size_t i = 0; i < corner_uv.size(); ++i) mesh.TC.row(Eigen::Index(i)) = corner_uv[i].transpose();
    mesh.TC.row(mesh.TC.rows() - 1).setZero();
    mesh.FTC.resize(mesh.F.rows(), 3);
    for (std::size_t f = 0; f < tri_uv.size(); ++f)
      mesh.FTC.row(Eigen::Index(f)) =
          tri_uv[f](0) < 0 ? Eigen::RowVector3i::Constant(int(corner_uv.size())) : Eigen::RowVector3i(tri_uv[f].transpose());
  }
  mesh.texture_name = texture_name;
  mesh.units = units;
  validate_mesh(mesh, source);
  return mesh;
}

Mesh read_ply(const fs::path& path, bool load_texture) {
  const std::string bytes = read_file(path);
  Mesh mesh = parse_ply(bytes, path.string());
  if (load_texture && !mesh.texture_name.empty()) {
    const fs::path tex = path.parent_path() / mesh.texture_name;
    std::error_code ec;
    if (fs::exists(tex, ec))
      mesh.texture = read_image(tex);
    else
      spdlog::warn("{}: texture '{}' named in its header is missing", path.string(), mesh.texture_name);
  }
  return mesh;
}

namespace {
template <class T>
void put(std::string& out, T value) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}
}  // namespace

std::vector<fs::path> write_ply(const fs::path& path, const Mesh& mesh, bool ascii) {
  validate_mesh(mesh, path.string());
  std::vector<fs::path> written;
  const bool textured = !mesh.texture.empty();
  const fs::path png = fs::path(path).replace_extension(".png");
  const bool vertex_uv = mesh.has_per_vertex_uv();
  const bool corner_uv = mesh.has_uv() && !vertex_uv;
  const bool colours = mesh.VC.rows() == mesh.V.rows();
  try {
    if (textured) {
      write_image(png, mesh.texture);
      written.push_back(png);
    }
    std::string out;
    out += "ply\nformat ";
    out += ascii ? "ascii 1.0\n" : "binary_little_endian 1.0\n";
    out += "comment facerig " FACERIG_VERSION "\n";
    if (!mesh.units.empty()) out += "comment units " + mesh.units + "\n";
    if (textured) out += "comment TextureFile " + png.filename().string() + "\n";
    out += "element vertex " + std::to_string(mesh.V.rows()) + "\n";
    // Doubles keep positions exact; scans written by us read back bit for bit.
    out += "property double x\nproperty double y\nproperty double z\n";
    if (vertex_uv) out += "property double s\nproperty double t\n";
    if (colours) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out += "element face " + std::to_string(mesh.F.rows()) + "\n";
    out += "property list uchar int vertex_indices\n";
    if (corner_uv) out += "property list uchar double texcoord\n";
    out += "end_header\n";
    auto colour_byte = [](double c) {
      return static_cast<std::uint8_t>(std::clamp(std::lround(c * 255.0), 0L, 255L));
    };
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
      if (ascii) {
        for (int k = 0; k < 3; ++k) append_number(out, mesh.V(i, k)), out += ' ';
        if (vertex_uv) append_number(out, mesh.TC(i, 0)), out += ' ', append_number(out, mesh.TC(i, 1)), out += ' ';
        if (colours)
          for (int k = 0; k < 3; ++k) append_number(out, int(colour_byte(mesh.VC(i, k)))), out += ' ';
        out.back() = '\n';
      } else {
        for (int k = 0; k < 3; ++k) put(out, mesh.V(i, k));
        if (vertex_uv) put(out, mesh.TC(i, 0)), put(out, mesh.TC(i, 1));
        if (colours)
          for (int k = 0; k < 3; ++k) put(out, colour_byte(mesh.VC(i, k)));
      }
    }
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      if (ascii) {
        out += "3";
        for (int c = 0; c < 3; ++c) out += ' ', append_number(out, mesh.F(f, c));
        if (corner_uv) {
          out += " 6";
          for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 2; ++k) out += ' ', append_number(out, mesh.TC(mesh.FTC(f, c), k));
        }
        out += '\n';
      } else {
        put(out, std::uint8_t(3));
        for (int c = 0; c < 3; ++c) put(out, std::int32_t(mesh.F(f, c)));
        if (corner_uv) {
          put(out, std::uint8_t(6));
          for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 2; ++k) put(out, mesh.TC(mesh.FTC(f, c), k));
        }
      }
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
