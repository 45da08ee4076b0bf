// facerig info: what a mesh, rig, landmark file or subject holds.
#include "app/verbs.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/files.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "io/subject.h"
#include "landmarks/facerig48.h"
#include "landmarks/pts.h"
#include "rig/rig.h"

namespace facerig::app {
namespace fs = std::filesystem;

namespace {
nlohmann::ordered_json mesh_info(const Mesh& m) {
  nlohmann::ordered_json j;
  j["vertices"] = m.V.rows();
  j["triangles"] = m.F.rows();
  j["texture_coordinates"] = m.TC.rows();
  j["uv_per_vertex"] = m.has_per_vertex_uv();
  j["vertex_colours"] = m.VC.rows() > 0;
  j["texture"] = m.texture.empty() ? nlohmann::ordered_json(nullptr)
                                   : nlohmann::ordered_json({m.texture.width, m.texture.height, m.texture.channels});
  const auto b = bounds(m.V);
  j["bounds_min"] = {b(0, 0), b(0, 1), b(0, 2)};
  j["bounds_max"] = {b(1, 0), b(1, 1), b(1, 2)};
  j["units"] = m.units;
  nlohmann::ordered_json t = nlohmann::ordered_json::array();
  for (const auto& mt : m.targets) t.push_back(mt.name);
  j["morph_targets"] = t;
  return j;
}
}  // namespace

int run_info(const InfoArgs& a) {
  std::error_code ec;
  nlohmann::ordered_json j;
  const std::string ext = extension_of(a.path);
  if (fs::is_directory(a.path, ec) || a.path.filename() == "subject.json") {
    const io::Subject s = io::read_subject(a.path);
    j["subject"] = s.name;
    j["units"] = s.units;
    for (const auto& e : s.captures) {
      const io::Capture c = io::load_capture(s, e);
      auto mi = mesh_info(c.mesh);
      mi["face_size_h"] = landmarks::face_size(c.landmarks);
      j["captures"][e.name] = mi;
    }
  } else if (ext == ".json") {
    const auto l = landmarks::read_landmarks(a.path);
    j["convention"] = "facerig-48";
    j["landmarks"] = landmarks::kCount;
    j["face_size_h"] = landmarks::face_size(l);
  } else if (ext == ".pts") {
    const auto p = landmarks::read_pts(a.path);
    j["points"] = p.P.rows();
    j["ibug_first"] = p.ibug.front();
  } else if (ext == ".glb" || ext == ".gltf") {
    // A glTF: the mesh, each morph target's size, then what facerig recorded (rig metadata,
    // animation; nothing for other tools' files).
    const rig::RigFile file = rig::read_rig_file(a.path);
    const rig::Rig& r = file.rig;
    Mesh m = r.neutral;
    m.targets = r.shapes;
    j = mesh_info(m);
    nlohmann::ordered_json shapes = nlohmann::ordered_json::object();
    for (const auto& sh : r.shapes) {
      const Eigen::VectorXd len = sh.D.rowwise().norm();
      shapes[sh.name] = {{"mean_displacement", len.mean()}, {"max_displacement", len.maxCoeff()}};
    }
    if (!r.shapes.empty()) j["shapes"] = shapes;
    for (const auto& [k, v] : file.facerig_extras.items())
      if (k != "units") j["facerig"][k] = v;
  } else {
    j = mesh_info(io::read_mesh(a.path));
  }
  std::printf("%s\n", a.json ? j.dump().c_str() : j.dump(2).c_str());
  return 0;
}


}  // namespace facerig::app
