#include "rig/rig.h"

#include <utility>

#include <cmath>

#include "core/error.h"
#include "core/text.h"
#include "io/gltf.h"

namespace facerig::rig {

const MorphTarget* Rig::find(const std::string& name) const {
  for (const auto& s : shapes)
    if (s.name == name) return &s;
  return nullptr;
}

MorphTarget* Rig::find(const std::string& name) {
  return const_cast<MorphTarget*>(std::as_const(*this).find(name));
}

Weights parse_weights(const std::string& text) {
  Weights w;
  for (const std::string_view item : split_trimmed(text, ',')) {
    const std::size_t eq = item.find('=');
    double v = 0;
    if (eq == std::string_view::npos || eq == 0 || !parse_number(item.substr(eq + 1), v) || !std::isfinite(v))
      throw Error("'" + std::string(item) + "' is not shape=weight (e.g. joy=0.6)");
    w.emplace_back(std::string(item.substr(0, eq)), v);
  }
  return w;
}

Eigen::MatrixXd pose(const Rig& rig, const Weights& weights) {
  Eigen::MatrixXd V = rig.neutral.V;
  for (const auto& [name, w] : weights) {
    if (name == "neutral") continue;
    const MorphTarget* s = rig.find(name);
    if (!s) {
      std::string have;
      for (const auto& t : rig.shapes) have += (have.empty() ? "" : ", ") + t.name;
      throw Error("the rig has no shape '" + name + "' (it has: " + (have.empty() ? "none" : have) + ")");
    }
    if (!std::isfinite(w)) throw Error("weight of '" + name + "' is not finite");
    V += w * s->D;
  }
  return V;
}

void write_rig(const std::filesystem::path& path, const Rig& rig) {
  Mesh m = rig.neutral;
  m.targets = rig.shapes;
  nlohmann::json extras;
  extras["rig"] = rig.metadata;
  io::write_glb(path, m, extras);
}

RigFile read_rig_file(const std::filesystem::path& path) {
  io::GltfFile file = io::read_gltf_file(path);
  RigFile out;
  Rig& r = out.rig;
  r.neutral = std::move(file.mesh);
  r.shapes = std::move(r.neutral.targets);
  r.neutral.targets.clear();
  if (file.facerig_extras.contains("rig")) r.metadata = file.facerig_extras["rig"];
  out.facerig_extras = std::move(file.facerig_extras);
  out.animation = std::move(file.animation);
  return out;
}

Rig read_rig(const std::filesystem::path& path) { return read_rig_file(path).rig; }

}  // namespace facerig::rig
