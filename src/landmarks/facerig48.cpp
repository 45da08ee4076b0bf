#include "landmarks/facerig48.h"

#include <Eigen/Geometry>

#include <cmath>
#include <set>

#include "core/error.h"
#include "core/files.h"
#include "geometry/mesh_query.h"

namespace facerig::landmarks {

const std::array<std::string_view, kCount>& names() {
  static const std::array<std::string_view, kCount> n = {
      "contour_r1", "contour_r2", "contour_r3", "contour_r4", "chin",
      "contour_l4", "contour_l3", "contour_l2", "contour_l1", "temple_l",
      "forehead_l", "forehead_c", "forehead_r", "temple_r",
      "mouth_corner_r", "lip_upper_inner_r", "lip_upper_inner_c", "lip_upper_inner_l",
      "mouth_corner_l", "lip_lower_inner_l", "lip_lower_inner_c", "lip_lower_inner_r",
      "brow_outer_r", "brow_mid_r", "brow_inner_r", "brow_inner_l", "brow_mid_l", "brow_outer_l",
      "eye_outer_r", "eye_upper_r", "eye_inner_r", "eye_lower_r",
      "eye_inner_l", "eye_upper_l", "eye_outer_l", "eye_lower_l",
      "nose_bridge", "nose_tip", "nostril_r", "subnasale", "nostril_l",
      "lip_upper_outer_r", "lip_upper_outer_l", "lip_lower_outer_l", "lip_lower_outer_r",
      "cheek_r", "cheek_l", "mentolabial"};
  return n;
}

bool on_open_skin(int k) {
  static const std::array<bool, kCount> open = [] {
    std::array<bool, kCount> a{};
    for (const char* n : {"temple_l", "forehead_l", "forehead_c", "forehead_r", "temple_r", "brow_outer_r",
                          "brow_mid_r", "brow_inner_r", "brow_inner_l", "brow_mid_l", "brow_outer_l", "nose_bridge",
                          "cheek_r", "cheek_l", "mentolabial"})
      a[std::size_t(index_of(n))] = true;
    return a;
  }();
  return k >= 0 && k < kCount && open[std::size_t(k)];
}

int index_of(std::string_view name) {
  const auto& n = names();
  for (int i = 0; i < kCount; ++i)
    if (n[i] == name) return i;
  return -1;
}

double face_size(const Landmarks& l) {
  return (l.P.row(index_of("nose_bridge")) - l.P.row(index_of("chin"))).norm();
}

Landmarks template_landmarks(const Eigen::MatrixXd& V) {
  Landmarks l;
  l.P = V.topRows(kCount);
  return l;
}

Eigen::Matrix3d face_axes(const Landmarks& l) {
  return face_axes(l[index_of("eye_outer_r")].transpose(), l[index_of("eye_outer_l")].transpose(),
                   l[index_of("nose_bridge")].transpose(), l[index_of("chin")].transpose());
}

Eigen::Matrix3d face_axes(const Eigen::Vector3d& eye_outer_r, const Eigen::Vector3d& eye_outer_l,
                          const Eigen::Vector3d& nose_bridge, const Eigen::Vector3d& chin) {
  const Eigen::Vector3d x = (eye_outer_l - eye_outer_r).normalized();
  Eigen::Vector3d y = nose_bridge - chin;
  y = (y - y.dot(x) * x).normalized();
  Eigen::Matrix3d R;
  R.row(0) = x.transpose();
  R.row(1) = y.transpose();
  R.row(2) = x.cross(y).transpose();
  return R;
}

namespace {
std::string missing_list(const std::array<bool, kCount>& have) {
  std::string list;
  int n = 0;
  for (int i = 0; i < kCount; ++i)
    if (!have[i]) list += (n++ ? ", " : "") + std::string(names()[i]);
  return list;
}
}  // namespace

Landmarks parse_landmarks(std::string_view text, const std::string& source) {
  // JSON objects silently keep the last of repeated keys; the parse callback sees them all.
  std::set<std::string> seen_keys;
  std::string repeated;
  bool in_landmarks = false;
  std::string last_key, last_landmark;
  constexpr int max_depth = 64;  // a landmark file has 3 levels
  bool too_deep = false;
  nlohmann::json::parser_callback_t cb = [&](int d, nlohmann::json::parse_event_t event,
                                             nlohmann::json& parsed) {
    // Deeper values are dropped unbuilt: dump() and copies recurse and would overflow the stack.
    if ((event == nlohmann::json::parse_event_t::object_start ||
         event == nlohmann::json::parse_event_t::array_start) && d >= max_depth) {
      too_deep = true;
      return false;
    }
    if (event == nlohmann::json::parse_event_t::key) {
      if (d == 1) last_key = parsed.get<std::string>();
      if (d == 2 && in_landmarks) {
        const std::string k = parsed.get<std::string>();
        last_landmark = k;
        if (!seen_keys.insert(k).second && repeated.empty()) repeated = k;
      }
    } else if (event == nlohmann::json::parse_event_t::object_start) {
      if (d == 1 && last_key == "landmarks") in_landmarks = true;
    } else if (event == nlohmann::json::parse_event_t::object_end) {
      if (d == 1) in_landmarks = false;
    }
    return true;
  };
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text, cb);
  } catch (const nlohmann::json::exception& e) {
    // Name the point being read when the text broke (a number overflowing to infinity, say).
    const std::string at = in_landmarks && !last_landmark.empty()
                               ? " at landmark '" + last_landmark + "'" : "";
    throw Error(source + ": not valid JSON" + at + " (" + e.what() + ")");
  }
  if (too_deep) throw Error(source + ": JSON nested more than " + std::to_string(max_depth) + " levels deep");
  if (!doc.is_object()) throw Error(source + ": a landmark file must be a JSON object");
  if (!doc.contains("convention"))
    throw Error(source + ": no \"convention\" (expected \"facerig-48\")");
  if (!doc["convention"].is_string() || doc["convention"].get<std::string>() != "facerig-48")
    throw Error(source + ": convention is " + doc["convention"].dump() + ", expected \"facerig-48\"");
  if (!doc.contains("landmarks") || !doc["landmarks"].is_object())
    throw Error(source + ": no \"landmarks\" object");
  if (!repeated.empty()) throw Error(source + ": landmark '" + repeated + "' is given more than once");
  Landmarks out;
  std::array<bool, kCount> have{};
  for (auto it = doc["landmarks"].begin(); it != doc["landmarks"].end(); ++it) {
    const int i = index_of(it.key());
    if (i < 0) throw Error(source + ": unknown landmark '" + it.key() + "' (not in facerig-48)");
    const auto& v = it.value();
    if (!v.is_array() || v.size() != 3)
      throw Error(source + ": landmark '" + it.key() + "' must be [x, y, z]");
    for (int k = 0; k < 3; ++k) {
      if (!v[k].is_number())
        throw Error(source + ": landmark '" + it.key() + "' has a coordinate that is not a number");
      const double x = v[k].get<double>();
      if (!std::isfinite(x))
        throw Error(source + ": landmark '" + it.key() + "' has a non-finite coordinate");
      out.P(i, k) = x;
    }
    have[i] = true;
  }
  const std::string missing = missing_list(have);
  if (!missing.empty()) throw Error(source + ": missing landmarks: " + missing);
  return out;
}

Landmarks read_landmarks(const std::filesystem::path& path) {
  return parse_landmarks(read_file(path), path.string());
}

nlohmann::ordered_json landmarks_to_json(const Landmarks& l, const nlohmann::json& extra) {
  nlohmann::ordered_json j;
  j["convention"] = "facerig-48";
  nlohmann::ordered_json pts = nlohmann::ordered_json::object();
  for (int i = 0; i < kCount; ++i)
    pts[std::string(names()[i])] = {l.P(i, 0), l.P(i, 1), l.P(i, 2)};
  j["landmarks"] = pts;
  if (extra.is_object())
    for (auto it = extra.begin(); it != extra.end(); ++it)
      if (it.key() != "convention" && it.key() != "landmarks") j[it.key()] = it.value();
  return j;
}

void write_landmarks(const std::filesystem::path& path, const Landmarks& l, const nlohmann::json& extra) {
  for (int i = 0; i < kCount; ++i)
    if (!l.P.row(i).allFinite())
      throw file_error(path, "landmark '" + std::string(names()[i]) + "' is not finite; not written");
  write_file_atomically(path, landmarks_to_json(l, extra).dump(1) + "\n");
}

Landmarks landmarks_from_vertices(const nlohmann::json& map, const Eigen::MatrixXd& V,
                                  const std::string& source) {
  if (!map.is_object()) throw Error(source + ": landmark_vertices must be an object of name: vertex id");
  Landmarks out;
  std::array<bool, kCount> have{};
  for (auto it = map.begin(); it != map.end(); ++it) {
    const int i = index_of(it.key());
    if (i < 0) throw Error(source + ": unknown landmark '" + it.key() + "' in landmark_vertices");
    if (!it.value().is_number_integer())
      throw Error(source + ": landmark_vertices '" + it.key() + "' is not a vertex id");
    const long long v = it.value().get<long long>();
    if (v < 0 || v >= V.rows())
      throw Error(source + ": landmark_vertices '" + it.key() + "' = " + std::to_string(v) +
                  " but the mesh has " + std::to_string(V.rows()) + " vertices");
    out.P.row(i) = V.row(Eigen::Index(v));
    have[i] = true;
  }
  const std::string missing = missing_list(have);
  if (!missing.empty()) throw Error(source + ": landmark_vertices lacks " + missing);
  return out;
}

void check_on_surface(const Landmarks& l, const geometry::MeshQuery& surface,
                      const std::string& source, double fraction) {
  const double h = face_size(l);
  if (!(h > 0)) throw Error(source + ": nose_bridge and chin coincide; landmarks are degenerate");
  const double tol = fraction * h;
  for (int i = 0; i < kCount; ++i) {
    const auto hit = surface.closest_point(l.P.row(i).transpose(), tol);
    if (!hit) {
      const auto far = surface.closest_point(l.P.row(i).transpose());
      const double d = far ? far->distance : std::numeric_limits<double>::infinity();
      throw Error(source + ": landmark '" + std::string(names()[i]) + "' is " +
                  std::to_string(d) + " from the mesh surface (more than " +
                  std::to_string(fraction) + " h = " + std::to_string(tol) + "): wrong mesh or units?");
    }
  }
}

}  // namespace facerig::landmarks
