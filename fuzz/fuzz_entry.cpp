#include "fuzz_entry.h"

#include <cmath>
#include <set>
#include <spdlog/spdlog.h>

#include "core/error.h"
#include "core/mesh.h"
#include "io/gltf.h"
#include "io/obj.h"
#include "io/ply.h"
#include "io/subject.h"
#include "landmarks/facerig48.h"
#include "landmarks/ibug68.h"
#include "landmarks/pts.h"

namespace facerig::fuzz {

namespace {

std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

void require(bool ok, const std::string& reader, const std::string& what) {
  if (!ok) throw InvariantViolation(reader + ": " + what);
}

bool known_units(const std::string& u) {
  return u.empty() || u == "mm" || u == "cm" || u == "dm" || u == "m";
}

// What every reader promises of the mesh it returns (core/mesh.h).
void check_mesh(const Mesh& mesh, const std::string& reader) {
  try {
    validate_mesh(mesh, reader);
  } catch (const Error& e) {
    throw InvariantViolation(std::string("returned a mesh that fails validate_mesh: ") + e.what());
  }
  require(mesh.TC.rows() > 0 || mesh.FTC.size() == 0, reader, "FTC is set but TC is empty");
  require(known_units(mesh.units), reader, "unknown units '" + mesh.units + "'");
  if (!mesh.texture.empty())
    require(mesh.texture.channels >= 1 && mesh.texture.channels <= 4 &&
                mesh.texture.pixels.size() == std::size_t(mesh.texture.width) *
                                                  std::size_t(mesh.texture.height) *
                                                  std::size_t(mesh.texture.channels),
            reader, "texture size does not match its pixels");
  for (const MorphTarget& t : mesh.targets) require(!t.name.empty(), reader, "a morph target has no name");
}

}  // namespace

void quiet_logging() { spdlog::set_level(spdlog::level::off); }

int fuzz_obj(const std::uint8_t* data, std::size_t size) {
  Mesh mesh;
  try {
    mesh = io::parse_obj(as_text(data, size), "fuzz.obj");
  } catch (const Error&) {
    return 0;
  }
  check_mesh(mesh, "parse_obj");
  require(mesh.texture.empty(), "parse_obj", "loaded a texture from memory");
  return 0;
}

int fuzz_ply(const std::uint8_t* data, std::size_t size) {
  Mesh mesh;
  try {
    mesh = io::parse_ply(as_text(data, size), "fuzz.ply");
  } catch (const Error&) {
    return 0;
  }
  check_mesh(mesh, "parse_ply");
  require(mesh.texture.empty(), "parse_ply", "loaded a texture from memory");
  return 0;
}

int fuzz_glb(const std::uint8_t* data, std::size_t size) {
  Mesh mesh;
  try {
    mesh = io::parse_glb(as_text(data, size), "fuzz.glb");
  } catch (const Error&) {
    return 0;
  }
  check_mesh(mesh, "parse_glb");
  require(!mesh.units.empty(), "parse_glb", "a GLB mesh has no units");
  // The same bytes with a morph target applied (the subject's "morph_target") and without
  // the texture must read too, to the same topology.
  if (!mesh.targets.empty()) {
    io::ReadOptions options;
    options.morph_target = mesh.targets.front().name;
    options.load_texture = false;
    Mesh shape;
    try {
      shape = io::parse_glb(as_text(data, size), "fuzz.glb", options);
    } catch (const Error& e) {
      // Only a sum of finite values that overflows may be refused here.
      require(std::string_view(e.what()).find("non-finite") != std::string_view::npos, "parse_glb",
              std::string("refuses a morph target it listed: ") + e.what());
      return 0;
    }
    check_mesh(shape, "parse_glb (morph target)");
    require(shape.V.rows() == mesh.V.rows() && shape.F == mesh.F, "parse_glb",
            "applying a morph target changed the topology");
  }
  return 0;
}

int fuzz_landmarks(const std::uint8_t* data, std::size_t size) {
  landmarks::Landmarks l;
  try {
    l = landmarks::parse_landmarks(as_text(data, size), "fuzz.landmarks.json");
  } catch (const Error&) {
    return 0;
  }
  require(l.P.allFinite(), "parse_landmarks", "returned a non-finite landmark");
  return 0;
}

int fuzz_pts(const std::uint8_t* data, std::size_t size) {
  landmarks::Points2D p;
  try {
    p = landmarks::parse_pts(as_text(data, size), "fuzz.pts");
  } catch (const Error&) {
    return 0;
  }
  const auto n = p.P.rows();
  require(n == 68 || n == 51, "parse_pts", "returned " + std::to_string(n) + " points");
  require(p.P.cols() == 2 && p.P.allFinite(), "parse_pts", "returned non-finite points");
  require(p.ibug.size() == std::size_t(n), "parse_pts", "ibug numbers do not match the points");
  for (std::size_t i = 0; i < p.ibug.size(); ++i)
    require(p.ibug[i] == int(i) + (n == 68 ? 1 : 18), "parse_pts", "wrong iBUG number");
  return 0;
}

int fuzz_ibug68(const std::uint8_t* data, std::size_t size) {
  landmarks::Ibug68 b;
  try {
    b = landmarks::parse_ibug68(as_text(data, size), "fuzz.ibug68.txt");
  } catch (const Error&) {
    return 0;
  }
  require(b.count() >= 1, "parse_ibug68", "returned no points");
  for (const auto& p : b.points)
    if (p) require(p->allFinite(), "parse_ibug68", "returned a non-finite point");
  return 0;
}

int fuzz_subject(const std::uint8_t* data, std::size_t size) {
  io::Subject s;
  try {
    s = io::parse_subject(as_text(data, size), "fuzz-subject", "fuzz-subject/subject.json");
  } catch (const Error&) {
    return 0;
  }
  const std::string r = "parse_subject";
  require(!s.name.empty(), r, "subject has no name");
  require(s.units == "mm" || s.units == "cm" || s.units == "dm" || s.units == "m", r,
          "unknown units '" + s.units + "'");
  require(!s.captures.empty() && s.captures.front().name == "neutral", r, "neutral is not first");
  std::set<std::string> names;
  for (const auto& c : s.captures) {
    require(!c.name.empty(), r, "a capture has no name");
    require(names.insert(c.name).second, r, "capture '" + c.name + "' is listed twice");
    require(!c.mesh.empty(), r, "capture '" + c.name + "' has no mesh file");
    require(c.landmarks.has_value() != c.landmark_vertices.is_object(), r,
            "capture '" + c.name + "' needs exactly one of landmarks / landmark_vertices");
    require(c.landmark_vertices.is_null() || c.landmark_vertices.is_object(), r,
            "capture '" + c.name + "' landmark_vertices is not an object");
    require(s.find(c.name) == &c, r, "find('" + c.name + "') does not find it");
  }
  return 0;
}

const std::vector<Reader>& readers() {
  static const std::vector<Reader> r = {
      {"obj", fuzz_obj},   {"ply", fuzz_ply},       {"glb", fuzz_glb},         {"landmarks", fuzz_landmarks},
      {"pts", fuzz_pts},   {"ibug68", fuzz_ibug68}, {"subject", fuzz_subject},
  };
  return r;
}

}  // namespace facerig::fuzz
