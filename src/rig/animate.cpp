#include "rig/animate.h"

#include <cmath>

#include "core/error.h"
#include "core/text.h"

namespace facerig::rig {

std::vector<Key> parse_keys(const std::string& text) {
  std::vector<Key> keys;
  for (const std::string_view item : split_trimmed(text, ';')) {
    const std::size_t colon = item.find(':');
    Key k;
    const std::string_view time = trim(item.substr(0, colon == std::string_view::npos ? 0 : colon));
    if (colon == std::string_view::npos || !parse_number(time, k.time) || !std::isfinite(k.time))
      throw Error("'" + std::string(item) + "' is not TIME:weights (e.g. 1.5:joy=1,surprise=0.2)");
    const std::string_view w = trim(item.substr(colon + 1));
    if (w != "neutral") k.weights = parse_weights(std::string(w));
    if (!keys.empty() && !(k.time > keys.back().time))
      throw Error("key at " + std::string(time) + " s does not come after " +
                  std::to_string(keys.back().time) + " s");
    keys.push_back(std::move(k));
  }
  if (keys.empty()) throw Error("no keys");
  return keys;
}

io::MorphAnimation animate(const Rig& rig, const std::vector<Key>& keys, double fps, Curve curve) {
  if (!(fps > 0 && fps <= 1000)) throw Error("the frame rate must be in (0, 1000] frames per second");
  if (keys.empty()) throw Error("animation: no keys");
  const auto k = Eigen::Index(rig.shapes.size());
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(Eigen::Index(keys.size()), k);
  for (std::size_t i = 0; i < keys.size(); ++i)
    for (const auto& [name, w] : keys[i].weights) {
      Eigen::Index col = -1;
      for (Eigen::Index j = 0; j < k; ++j)
        if (rig.shapes[std::size_t(j)].name == name) col = j;
      if (col < 0) pose(rig, {{name, w}});  // throws the message listing the rig's shapes
      W(Eigen::Index(i), col) = w;
    }
  io::MorphAnimation a;
  const double t0 = keys.front().time, t1 = keys.back().time;
  const auto frames = std::size_t(std::floor((t1 - t0) * fps + 1e-9)) + 1;
  for (std::size_t f = 0; f < frames; ++f) a.times.push_back(t0 + double(f) / fps);
  if (t1 - a.times.back() > 1e-9) a.times.push_back(t1);
  a.weights.resize(Eigen::Index(a.times.size()), k);
  std::size_t seg = 0;
  for (std::size_t f = 0; f < a.times.size(); ++f) {
    const double t = a.times[f];
    while (seg + 2 < keys.size() && t > keys[seg + 1].time) ++seg;
    if (keys.size() == 1) {
      a.weights.row(Eigen::Index(f)) = W.row(0);
      continue;
    }
    double s = std::clamp((t - keys[seg].time) / (keys[seg + 1].time - keys[seg].time), 0.0, 1.0);
    if (curve == Curve::smooth) s = s * s * (3 - 2 * s);
    a.weights.row(Eigen::Index(f)) = (1 - s) * W.row(Eigen::Index(seg)) + s * W.row(Eigen::Index(seg + 1));
  }
  return a;
}

void write_animated_rig(const std::filesystem::path& path, const Rig& rig, const io::MorphAnimation& animation,
                        const nlohmann::json& info) {
  Mesh m = rig.neutral;
  m.targets = rig.shapes;
  nlohmann::json extras;
  extras["rig"] = rig.metadata;
  extras["animation"] = info.is_null() ? nlohmann::json::object() : info;
  extras["animation"]["frames"] = animation.times.size();
  io::write_glb(path, m, extras, &animation);
}

}  // namespace facerig::rig
