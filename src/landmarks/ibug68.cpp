#include "landmarks/ibug68.h"

#include <Eigen/Geometry>
#include <set>

#include "core/error.h"
#include "core/files.h"
#include "core/text.h"
#include "geometry/mesh_query.h"

namespace facerig::landmarks {

std::size_t Ibug68::count() const {
  std::size_t n = 0;
  for (const auto& p : points) n += p.has_value();
  return n;
}

Ibug68 parse_ibug68(std::string_view text, const std::string& source) {
  Ibug68 out;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    std::size_t a = line.find_first_not_of(" \t");
    if (a == std::string_view::npos || line[a] == '#') continue;
    std::vector<std::string_view> w;
    while (a != std::string_view::npos && a < line.size()) {
      std::size_t b = line.find_first_of(" \t,", a);
      if (b == std::string_view::npos) b = line.size();
      w.push_back(line.substr(a, b - a));
      a = line.find_first_not_of(" \t,", b);
    }
    const std::string where = source + " line " + std::to_string(line_no);
    int n = 0;
    if (w.size() != 4 || !parse_number(w[0], n))
      throw Error(where + ": expected 'N x y z' (N the iBUG number)");
    if (n < 1 || n > 68) throw Error(where + ": iBUG number " + std::to_string(n) + " is not in 1..68");
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k)
      if (!parse_number(w[k + 1], p[k]) || !std::isfinite(p[k]))
        throw Error(where + ": coordinate '" + std::string(w[k + 1]) + "' of iBUG " + std::to_string(n) +
                    " is not a finite number");
    if (out.points[n - 1]) throw Error(where + ": iBUG " + std::to_string(n) + " is given twice");
    out.points[n - 1] = p;
  }
  if (out.count() == 0) throw Error(source + ": no iBUG points in the file");
  return out;
}

Ibug68 read_ibug68(const std::filesystem::path& path) { return parse_ibug68(read_file(path), path.string()); }

namespace {
// One rule of landmarks-48.md: either an iBUG point, or a guide G = mean(ids) + up * h y.
struct Rule {
  const char* name;
  std::vector<int> ibug;  // 1-based
  double up = 0;          // multiple of h along y
  bool constructed = false;
};

const std::vector<Rule>& rules() {
  static const std::vector<Rule> r = {
      {"contour_r1", {1}}, {"contour_r2", {3}}, {"contour_r3", {5}}, {"contour_r4", {7}},
      {"chin", {9}}, {"contour_l4", {11}}, {"contour_l3", {13}}, {"contour_l2", {15}},
      {"contour_l1", {17}},
      {"temple_l", {17, 27}, 0.15, true}, {"forehead_l", {25}, 0.33, true},
      {"forehead_c", {28}, 0.40, true}, {"forehead_r", {20}, 0.33, true},
      {"temple_r", {1, 18}, 0.15, true},
      {"mouth_corner_r", {61}}, {"lip_upper_inner_r", {62}}, {"lip_upper_inner_c", {63}},
      {"lip_upper_inner_l", {64}}, {"mouth_corner_l", {65}}, {"lip_lower_inner_l", {66}},
      {"lip_lower_inner_c", {67}}, {"lip_lower_inner_r", {68}},
      {"brow_outer_r", {18}}, {"brow_mid_r", {20}}, {"brow_inner_r", {22}},
      {"brow_inner_l", {23}}, {"brow_mid_l", {25}}, {"brow_outer_l", {27}},
      {"eye_outer_r", {37}}, {"eye_upper_r", {38, 39}, 0, true}, {"eye_inner_r", {40}},
      {"eye_lower_r", {41, 42}, 0, true}, {"eye_inner_l", {43}}, {"eye_upper_l", {44, 45}, 0, true},
      {"eye_outer_l", {46}}, {"eye_lower_l", {47, 48}, 0, true},
      {"nose_bridge", {28}}, {"nose_tip", {31}}, {"nostril_r", {32}}, {"subnasale", {34}},
      {"nostril_l", {36}},
      {"lip_upper_outer_r", {51}}, {"lip_upper_outer_l", {53}}, {"lip_lower_outer_l", {57}},
      {"lip_lower_outer_r", {59}},
      {"cheek_r", {32, 3}, 0, true}, {"cheek_l", {36, 15}, 0, true},
      {"mentolabial", {58, 9}, 0, true}};
  return r;
}
}  // namespace

std::vector<int> fill_missing_ibug68(Ibug68& ibug, const Ibug68& reference,
                                     const geometry::MeshQuery& scan, const std::string& source) {
  std::vector<int> shared, filled;
  for (int k = 0; k < 68; ++k) {
    if (ibug.points[k] && reference.points[k]) shared.push_back(k);
    if (!ibug.points[k] && !reference.points[k])
      throw Error(source + ": iBUG " + std::to_string(k + 1) + " is in neither the file nor the reference");
  }
  if (shared.size() < 6)
    throw Error(source + ": only " + std::to_string(shared.size()) + " points shared with the reference (need 6)");
  Eigen::Matrix3Xd from(3, Eigen::Index(shared.size())), to(3, Eigen::Index(shared.size()));
  for (std::size_t i = 0; i < shared.size(); ++i) {
    from.col(Eigen::Index(i)) = *reference.points[shared[i]];
    to.col(Eigen::Index(i)) = *ibug.points[shared[i]];
  }
  const Eigen::Matrix4d T = Eigen::umeyama(from, to, true);
  for (int k = 0; k < 68; ++k) {
    if (ibug.points[k]) continue;
    const Eigen::Vector3d p = (T * reference.points[k]->homogeneous()).head<3>();
    const auto c = scan.closest_point(p);
    ibug.points[k] = c ? c->point : p;
    filled.push_back(k + 1);
  }
  return filled;
}

Conversion landmarks_from_ibug68(const Ibug68& ibug, const geometry::MeshQuery& scan,
                                 const std::string& source) {
  std::set<int> missing;
  for (int n : {ibug::kEyeOuterR, ibug::kEyeOuterL, ibug::kNoseBridge, ibug::kChin})
    if (!ibug.points[ibug::ibug_index(n)]) missing.insert(n);
  for (const Rule& r : rules())
    for (int n : r.ibug)
      if (!ibug.points[n - 1]) missing.insert(n);
  if (!missing.empty()) {
    std::string list;
    for (int n : missing) list += (list.empty() ? "" : ", ") + std::to_string(n);
    throw Error(source + ": the facerig-48 rules need iBUG points the file lacks: " + list);
  }
  auto P = [&](int n) { return *ibug.points[ibug::ibug_index(n)]; };
  const Eigen::Vector3d R = P(ibug::kEyeOuterR), L = P(ibug::kEyeOuterL), N = P(ibug::kNoseBridge), C = P(ibug::kChin);
  const double h = (N - C).norm();
  Eigen::Vector3d x = L - R;
  if (!(h > 0) || !(x.norm() > 0)) throw Error(source + ": degenerate iBUG points (eye corners or nose/chin coincide)");
  x.normalize();
  if (!(((N - C) - (N - C).dot(x) * x).norm() > 1e-9 * h))
    throw Error(source + ": degenerate iBUG points (chin-nose line along the eyes)");
  const Eigen::Matrix3d axes = face_axes(R, L, N, C);  // rows: left, up, out
  const Eigen::Vector3d y = axes.row(1).transpose(), z = axes.row(2).transpose();

  Conversion out;
  out.out = z, out.h = h;
  const auto& rs = rules();
  for (std::size_t i = 0; i < rs.size(); ++i) {
    const Rule& r = rs[i];
    const int idx = index_of(r.name);
    if (!r.constructed) {
      out.landmarks.P.row(idx) = out.guide.P.row(idx) = P(r.ibug[0]).transpose();
      out.how[idx] = Construction::given;
      continue;
    }
    Eigen::Vector3d G = Eigen::Vector3d::Zero();
    for (int n : r.ibug) G += P(n);
    G /= double(r.ibug.size());
    G += r.up * h * y;
    out.guide.P.row(idx) = G.transpose();
    const auto hit = scan.first_hit(G + 2 * h * z, -z, 0, 4 * h);
    if (hit) {
      out.landmarks.P.row(idx) = hit->point.transpose();
      out.how[idx] = Construction::ray;
    } else {
      const auto near = scan.closest_point(G);
      if (!near) throw Error(source + ": the mesh has no surface near '" + std::string(r.name) + "'");
      out.landmarks.P.row(idx) = near->point.transpose();
      out.how[idx] = Construction::closest;
    }
  }
  return out;
}

}  // namespace facerig::landmarks
