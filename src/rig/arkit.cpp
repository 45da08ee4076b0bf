#include "rig/arkit.h"

#include <cctype>
#include <cmath>

#include "core/error.h"
#include "core/files.h"
#include "core/text.h"

namespace facerig::rig {

namespace {

bool same_name(std::string_view a, std::string_view b) {
  return a.size() == b.size() && !a.empty() &&
         std::tolower(static_cast<unsigned char>(a[0])) == std::tolower(static_cast<unsigned char>(b[0])) &&
         a.substr(1) == b.substr(1);
}

const MorphTarget* named(const std::vector<MorphTarget>& source, std::string_view name) {
  for (const auto& s : source)
    if (same_name(s.name, name)) return &s;
  return nullptr;
}

// A CSV row's fields, each trimmed, empty ones kept.
std::vector<std::string_view> fields(std::string_view line) {
  std::vector<std::string_view> f = split(line, ',');
  for (auto& x : f) x = trim(x);
  return f;
}

// HH:MM:SS:FF or HH:MM:SS:FF.fff, in seconds.
bool parse_timecode(std::string_view text, double fps, double& seconds) {
  const std::vector<std::string_view> parts = split(text, ':');
  if (parts.size() != 4) return false;
  double v[4];
  for (int k = 0; k < 4; ++k)
    if (!parse_number(parts[std::size_t(k)], v[k]) || !std::isfinite(v[k]) || v[k] < 0) return false;
  seconds = v[0] * 3600 + v[1] * 60 + v[2] + v[3] / fps;
  return true;
}

}  // namespace

const std::array<std::string_view, kArkitCount>& arkit_names() {
  static const std::array<std::string_view, kArkitCount> n = {
      "eyeBlinkLeft", "eyeLookDownLeft", "eyeLookInLeft", "eyeLookOutLeft", "eyeLookUpLeft", "eyeSquintLeft",
      "eyeWideLeft", "eyeBlinkRight", "eyeLookDownRight", "eyeLookInRight", "eyeLookOutRight", "eyeLookUpRight",
      "eyeSquintRight", "eyeWideRight", "jawForward", "jawLeft", "jawRight", "jawOpen", "mouthClose", "mouthFunnel",
      "mouthPucker", "mouthLeft", "mouthRight", "mouthSmileLeft", "mouthSmileRight", "mouthFrownLeft",
      "mouthFrownRight", "mouthDimpleLeft", "mouthDimpleRight", "mouthStretchLeft", "mouthStretchRight",
      "mouthRollLower", "mouthRollUpper", "mouthShrugLower", "mouthShrugUpper", "mouthPressLeft", "mouthPressRight",
      "mouthLowerDownLeft", "mouthLowerDownRight", "mouthUpperUpLeft", "mouthUpperUpRight", "browDownLeft",
      "browDownRight", "browInnerUp", "browOuterUpLeft", "browOuterUpRight", "cheekPuff", "cheekSquintLeft",
      "cheekSquintRight", "noseSneerLeft", "noseSneerRight", "tongueOut"};
  return n;
}

int arkit_index(std::string_view name) {
  const auto& n = arkit_names();
  for (int i = 0; i < kArkitCount; ++i)
    if (same_name(n[std::size_t(i)], name)) return i;
  return -1;
}

ArkitShapes arkit_shapes(const std::vector<MorphTarget>& source, Eigen::Index vertices) {
  ArkitShapes out;
  for (const std::string_view name : arkit_names()) {
    MorphTarget t{std::string(name), Eigen::MatrixXd::Zero(vertices, 3)};
    std::string from;
    auto add = [&](const MorphTarget& s) {
      if (s.D.rows() != vertices || s.D.cols() != 3)
        throw Error("ARKit shapes: source shape " + s.name + " has " + std::to_string(s.D.rows()) +
                    " rows, the face " + std::to_string(vertices));
      t.D += s.D;
      from += (from.empty() ? "" : "+") + s.name;
    };
    if (const MorphTarget* s = named(source, name)) {
      add(*s);
    } else {
      // ICT-FaceKit: eyeBlink_L for eyeBlinkLeft; both halves for the unsided browInnerUp, cheekPuff.
      const std::string n(name);
      const bool left = n.ends_with("Left"), right = n.ends_with("Right");
      const std::string stem = left ? n.substr(0, n.size() - 4) : right ? n.substr(0, n.size() - 5) : n;
      if (left || right) {
        if (const MorphTarget* half = named(source, stem + (left ? "_L" : "_R"))) add(*half);
      } else {
        const MorphTarget* l = named(source, stem + "_L");
        const MorphTarget* r = named(source, stem + "_R");
        if (l && r) add(*l), add(*r);
      }
    }
    if (from.empty()) out.missing.push_back(t.name);
    out.from.push_back(from);
    out.shapes.push_back(std::move(t));
  }
  return out;
}

std::vector<Key> parse_arkit_csv(std::string_view text, const std::string& source, double timecode_fps) {
  if (!(timecode_fps > 0)) throw Error(source + ": the timecode's frame rate must be positive");
  std::vector<std::string_view> lines;
  for (std::string_view line : split(text, '\n')) {
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!trim(line).empty()) lines.push_back(line);
  }
  if (lines.empty()) throw Error(source + ": empty; a Live Link Face take starts with Timecode,BlendShapeCount,EyeBlinkLeft,...");
  std::string_view header_line = lines.front();
  if (header_line.substr(0, 3) == "\xEF\xBB\xBF") header_line.remove_prefix(3);  // a UTF-8 byte-order mark
  const std::vector<std::string_view> header = fields(header_line);
  if (header.empty() || header[0] != "Timecode")
    throw Error(source + ": the first column is not Timecode (a Live Link Face take starts with "
                "Timecode,BlendShapeCount,EyeBlinkLeft,...)");
  std::vector<std::pair<std::size_t, std::string>> columns;  // column -> ARKit name
  for (std::size_t c = 1; c < header.size(); ++c)
    if (const int k = arkit_index(header[c]); k >= 0) columns.emplace_back(c, std::string(arkit_names()[std::size_t(k)]));
  if (columns.empty()) throw Error(source + ": no ARKit blendshape column (EyeBlinkLeft, JawOpen, ...) in its header");
  std::vector<Key> keys;
  double t0 = 0;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const std::vector<std::string_view> f = fields(lines[r]);
    const std::string where = source + " row " + std::to_string(r + 1);
    if (f.size() < header.size())
      throw Error(where + ": " + std::to_string(f.size()) + " columns, the header has " + std::to_string(header.size()));
    double t = 0;
    if (!parse_timecode(f[0], timecode_fps, t))
      throw Error(where + ": timecode '" + std::string(f[0]) + "' is not HH:MM:SS:FF or HH:MM:SS:FF.fff");
    if (keys.empty()) t0 = t;
    Key k;
    k.time = t - t0;
    if (!keys.empty() && !(k.time > keys.back().time))
      throw Error(where + ": timecode " + std::string(f[0]) + " does not come after the row before");
    for (const auto& [c, name] : columns) {
      double w = 0;
      if (!parse_number(f[c], w) || !std::isfinite(w))
        throw Error(where + ", column " + std::string(header[c]) + ": '" + std::string(f[c]) + "' is not a number");
      k.weights.emplace_back(name, w);
    }
    keys.push_back(std::move(k));
  }
  if (keys.empty()) throw Error(source + ": a header and no rows");
  return keys;
}

std::vector<Key> read_arkit_csv(const std::filesystem::path& path, double timecode_fps) {
  return parse_arkit_csv(read_file(path), path.string(), timecode_fps);
}

}  // namespace facerig::rig
