#include "io/subject.h"

#include "core/error.h"
#include "core/files.h"
#include "geometry/mesh_query.h"
#include "io/mesh_io.h"

namespace facerig::io {
namespace fs = std::filesystem;

const CaptureEntry* Subject::find(const std::string& n) const {
  for (const auto& c : captures)
    if (c.name == n) return &c;
  return nullptr;
}

Subject parse_subject(std::string_view text, const fs::path& dir, const std::string& source, bool landmarks_optional) {
  // Deeper values are dropped unbuilt: copying them into a CaptureEntry recurses and would
  // overflow the stack. A subject file has 4 levels.
  constexpr int max_depth = 64;
  bool too_deep = false;
  const nlohmann::ordered_json::parser_callback_t cb = [&](int d, nlohmann::ordered_json::parse_event_t event,
                                                           nlohmann::ordered_json&) {
    if ((event == nlohmann::ordered_json::parse_event_t::object_start ||
         event == nlohmann::ordered_json::parse_event_t::array_start) && d >= max_depth) {
      too_deep = true;
      return false;
    }
    return true;
  };
  nlohmann::ordered_json doc;
  try {
    doc = nlohmann::ordered_json::parse(text, cb);
  } catch (const nlohmann::json::exception& e) {
    throw Error(source + ": not valid JSON (" + e.what() + ")");
  }
  if (too_deep) throw Error(source + ": JSON nested more than " + std::to_string(max_depth) + " levels deep");
  if (!doc.is_object()) throw Error(source + ": must be a JSON object");
  Subject s;
  s.dir = dir;
  if (doc.contains("name")) {
    if (!doc["name"].is_string()) throw Error(source + ": \"name\" must be a string");
    s.name = doc["name"].get<std::string>();
  }
  if (s.name.empty()) s.name = dir.filename().string();
  if (!doc.contains("units") || !doc["units"].is_string())
    throw Error(source + ": \"units\" is missing (mm, cm, dm or m)");
  s.units = doc["units"].get<std::string>();
  try {
    metres_per_unit(s.units);
  } catch (const Error& e) {
    throw Error(source + ": \"units\": " + e.what());
  }
  if (!doc.contains("expressions") || !doc["expressions"].is_object())
    throw Error(source + ": \"expressions\" object is missing");
  for (auto it = doc["expressions"].begin(); it != doc["expressions"].end(); ++it) {
    const std::string where = source + ": expression '" + it.key() + "'";
    if (it.key().empty()) throw Error(source + ": an expression has an empty name");
    const auto& e = it.value();
    if (!e.is_object()) throw Error(where + " must be an object");
    CaptureEntry c;
    c.name = it.key();
    if (!e.contains("mesh") || !e["mesh"].is_string() || e["mesh"].get<std::string>().empty())
      throw Error(where + " has no \"mesh\"");
    c.mesh = dir / e["mesh"].get<std::string>();
    if (e.contains("landmarks")) {
      if (!e["landmarks"].is_string()) throw Error(where + ": \"landmarks\" must be a file name");
      c.landmarks = dir / e["landmarks"].get<std::string>();
    }
    if (e.contains("landmark_vertices")) {
      c.landmark_vertices = nlohmann::json(e["landmark_vertices"]);
      if (!c.landmark_vertices.is_object())
        throw Error(where + ": \"landmark_vertices\" must be an object of name: vertex id");
    }
    if (c.landmarks && !c.landmark_vertices.is_null())
      throw Error(where + " gives both \"landmarks\" and \"landmark_vertices\"; keep one");
    if (!c.landmarks && c.landmark_vertices.is_null() && !landmarks_optional)
      throw Error(where + " has neither \"landmarks\" nor \"landmark_vertices\" (build can find them: --detect-landmarks)");
    for (const char* key : {"gltf_mesh", "morph_target"})
      if (e.contains(key) && !e[key].is_string()) throw Error(where + ": \"" + key + "\" must be a string");
    if (e.contains("gltf_mesh")) c.gltf_mesh = e["gltf_mesh"].get<std::string>();
    if (e.contains("morph_target")) c.morph_target = e["morph_target"].get<std::string>();
    if (c.name == "neutral")
      s.captures.insert(s.captures.begin(), std::move(c));
    else
      s.captures.push_back(std::move(c));
  }
  if (s.captures.empty() || s.captures.front().name != "neutral")
    throw Error(source + ": \"expressions\" has no \"neutral\" (it is required)");
  return s;
}

Subject read_subject(const fs::path& dir_or_file, bool landmarks_optional) {
  std::error_code ec;
  const bool is_dir = fs::is_directory(dir_or_file, ec);
  const fs::path file = is_dir ? dir_or_file / "subject.json" : dir_or_file;
  const fs::path dir = is_dir ? dir_or_file : dir_or_file.parent_path();
  if (!fs::exists(file, ec))
    throw file_error(file, is_dir ? "no subject.json in this folder" : "no such file");
  Subject s = parse_subject(read_file(file), dir, file.string(), landmarks_optional);
  for (const auto& c : s.captures) {
    if (!fs::is_regular_file(c.mesh, ec))
      throw Error(file.string() + ": expression '" + c.name + "': mesh " + c.mesh.string() + " not found");
    if (c.landmarks && !fs::is_regular_file(*c.landmarks, ec))
      throw Error(file.string() + ": expression '" + c.name + "': landmarks " + c.landmarks->string() +
                  " not found");
  }
  return s;
}

Capture load_capture(const Subject& s, const CaptureEntry& e, bool all_textures) {
  Capture c;
  c.name = e.name;
  const std::string where = "expression '" + e.name + "'";
  try {
    ReadOptions opt;
    opt.gltf_mesh = e.gltf_mesh;
    opt.morph_target = e.morph_target;
    // Only the neutral's texture is used for a rig (as in the seed paper).
    opt.load_texture = all_textures || e.name == "neutral";
    c.mesh = read_mesh(e.mesh, opt);
  } catch (const Error& err) {
    throw Error(std::string(err.what()) + " (" + where + " of " + (s.dir / "subject.json").string() + ")");
  }
  // A GLB is read in its recorded units or metres; bring it to the subject's units.
  if (!c.mesh.units.empty() && c.mesh.units != s.units) {
    const double f = metres_per_unit(c.mesh.units) / metres_per_unit(s.units);
    c.mesh.V *= f;
    for (auto& t : c.mesh.targets) t.D *= f;
  }
  c.mesh.units = s.units;
  c.surface = std::make_shared<const geometry::MeshQuery>(c.mesh.V, c.mesh.F);
  if (e.landmarks) {
    c.landmarks = landmarks::read_landmarks(*e.landmarks);
  } else if (!e.landmark_vertices.is_null()) {
    c.landmarks = landmarks::landmarks_from_vertices(e.landmark_vertices, c.mesh.V,
                                                     e.mesh.string() + " (" + where + ")");
  } else {
    if (!s.detect_landmarks)
      throw Error((s.dir / "subject.json").string() + ": " + where + " has no landmarks and nothing was asked to find them");
    c.landmarks = s.detect_landmarks(e.name, e.mesh, c.mesh, *c.surface, e.mesh.string() + " (" + where + ")");
  }
  landmarks::check_on_surface(c.landmarks, *c.surface,
                              (e.landmarks ? e.landmarks->string() : e.mesh.string()) + " (" + where + ")");
  return c;
}

}  // namespace facerig::io
