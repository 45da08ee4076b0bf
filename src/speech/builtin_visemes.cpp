#include "speech/builtin_visemes.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "landmarks/facerig48.h"

namespace facerig::speech {

namespace {
double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}
}  // namespace

std::vector<MorphTarget> builtin_visemes(const Mesh& face) {
  const Eigen::MatrixXd& V = face.V;
  if (V.rows() < landmarks::kCount) throw Error("visemes: the face is not in template topology (fewer than 48 vertices)");
  auto L = [&](const char* name) -> Eigen::Vector3d { return V.row(landmarks::index_of(name)).transpose(); };
  // The face's own frame: x to its left, y up, z out of the face.
  const Eigen::Vector3d cr = L("mouth_corner_r"), cl = L("mouth_corner_l");
  Eigen::Vector3d x = (cl - cr).normalized();
  Eigen::Vector3d y = L("nose_bridge") - L("chin");  // up: not face_axes, whose x runs between the eyes
  const double h = landmarks::face_size(landmarks::template_landmarks(V));
  y = (y - y.dot(x) * x).normalized();
  const Eigen::Vector3d z = x.cross(y);
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const char* n : {"lip_upper_inner_r", "lip_upper_inner_c", "lip_upper_inner_l", "lip_lower_inner_l",
                        "lip_lower_inner_c", "lip_lower_inner_r"})
    m += L(n) / 6;
  const double w = (cl - cr).norm();
  const double gap = std::max(0.0, (L("lip_upper_inner_c") - L("lip_lower_inner_c")).dot(y));
  const Eigen::Index n = V.rows();
  // Local coordinates of every vertex and its weights in the mouth region.
  Eigen::MatrixXd local(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d d = V.row(i).transpose() - m;
    local.row(i) << d.dot(x), d.dot(y), d.dot(z);
  }
  auto to_world = [&](const Eigen::Vector3d& l) { return Eigen::Vector3d(l.x() * x + l.y() * y + l.z() * z); };
  // The jaw: everything below the lip line (fading over 3 % of h), pivoting about an axis
  // along x, 0.3 h above and 0.5 h behind the mouth (near the jaw joints).
  const Eigen::Vector3d pivot(0, 0.3 * h, -0.5 * h);
  auto jaw = [&](double degrees) {
    Eigen::MatrixXd D(n, 3);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(degrees * std::numbers::pi / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d p = local.row(i).transpose();
      // Lips part sharply at the mouth; beside it the cheek skin stretches over a wider band.
      const double band = 0.03 * h + 0.22 * h * smoothstep(0.3 * w, 1.1 * w, std::abs(p.x()));
      const double below = smoothstep(0.01 * h, 0.01 * h - band, p.y());
      const double cheek = 1 - smoothstep(0.45 * h, 0.6 * h, std::abs(p.x()) + std::max(0.0, p.y()));
      D.row(i) = to_world((R * (p - pivot) + pivot - p) * below * cheek).transpose();
    }
    return D;
  };
  auto mouth_weight = [&](const Eigen::Vector3d& p) {
    return std::exp(-std::pow(p.x() / (0.6 * w), 2) - std::pow(p.y() / (0.22 * h), 2));
  };
  // Rounding: the mouth narrows towards its centre and pushes forward.
  auto round = [&](double amount) {
    Eigen::MatrixXd D(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d p = local.row(i).transpose();
      const double g = mouth_weight(p);
      D.row(i) = to_world(Eigen::Vector3d(-0.5 * p.x(), -0.1 * p.y(), 0.06 * h) * amount * g).transpose();
    }
    return D;
  };
  // Spreading: the corners go outwards and a little up.
  auto spread = [&](double amount) {
    Eigen::MatrixXd D(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d p = local.row(i).transpose();
      const double g = mouth_weight(p);
      D.row(i) = to_world(Eigen::Vector3d(0.18 * p.x(), 0.01 * h * std::abs(p.x()) / w, -0.01 * h) * amount * g).transpose();
    }
    return D;
  };
  // Closure: the lips meet (the lower one rises most), pressed a little together.
  auto lips = [&](double lower_up, double upper_down, double lower_back) {
    Eigen::MatrixXd D(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d p = local.row(i).transpose();
      const double g = std::exp(-std::pow(p.x() / (0.55 * w), 2) - std::pow(p.y() / (0.12 * h), 2));
      const double lower = smoothstep(0.005 * h, -0.01 * h, p.y());
      D.row(i) = to_world(Eigen::Vector3d(0, lower * lower_up - (1 - lower) * upper_down, -lower * lower_back) * g).transpose();
    }
    return D;
  };
  std::vector<MorphTarget> out;
  auto add = [&](const std::string& name, const Eigen::MatrixXd& D) { out.push_back({"viseme_" + name, D}); };
  add("PP", lips(0.6 * gap, 0.4 * gap, 0.0));  // the inner lips meet
  add("FF", lips(0.6 * gap + 0.025 * h, 0.0, 0.04 * h) + jaw(1));
  add("TH", jaw(4) + spread(0.2));
  add("DD", jaw(5) + spread(0.2));
  add("kk", jaw(7));
  add("CH", jaw(4) + round(0.6));
  add("SS", jaw(2) + spread(0.4));
  add("nn", jaw(5) + spread(0.1));
  add("RR", jaw(4) + round(0.4));
  add("aa", jaw(12));
  add("E", jaw(7) + spread(0.5));
  add("I", jaw(4) + spread(0.8));
  add("O", jaw(9) + round(0.8));
  add("U", jaw(4) + round(1.1));
  // Eyes closed: each upper lid comes down to its lower lid, fading over the eye's size.
  Eigen::MatrixXd eyes = Eigen::MatrixXd::Zero(n, 3);
  for (const char* side : {"r", "l"}) {
    const std::string s(side);
    const Eigen::Vector3d up = L(("eye_upper_" + s).c_str()), low = L(("eye_lower_" + s).c_str());
    const Eigen::Vector3d inner = L(("eye_inner_" + s).c_str()), outer = L(("eye_outer_" + s).c_str());
    const Eigen::Vector3d c = 0.5 * (inner + outer);
    const double ew = (outer - inner).norm();
    const Eigen::Vector3d drop = (low - up) * 0.95;  // the upper lid onto the lower one
    const double centre_y = (up - c).dot(y);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d d = V.row(i).transpose() - c;
      const double u = d.dot(x) / (0.55 * ew), v = d.dot(y);
      if (v < 0) continue;  // the lower lid stays
      const double along = std::max(0.0, 1 - u * u);
      const double height = v <= centre_y ? 1.0 : std::exp(-std::pow((v - centre_y) / (0.6 * std::max(centre_y, 1e-9 * h)), 2));
      eyes.row(i) += (drop * along * height * smoothstep(0.0, 0.15 * ew, v)).transpose();
    }
  }
  out.push_back({"eyes_closed", eyes});
  return out;
}

}  // namespace facerig::speech
