#include "rig/mouth_interior.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "core/error.h"
#include "geometry/topology.h"
#include "landmarks/facerig48.h"

namespace facerig::rig {

namespace {

// The border loop through vertex `start`, following the border edges u -> v.
std::vector<int> border_loop_through(const Eigen::MatrixXi& F, int start) {
  std::map<int, int> next;
  for (const auto& [u, v] : geometry::border_edges(F)) next[u] = v;
  if (!next.count(start)) return {};
  std::vector<int> loop{start};
  for (int v = next[start]; v != start; v = next[v]) {
    if (!next.count(v) || loop.size() > next.size()) return {};  // not a closed loop
    loop.push_back(v);
  }
  return loop;
}

// The (unnormalised) normal of triangle f of P.
Eigen::RowVector3d triangle_normal(const Eigen::MatrixXd& P, const Eigen::RowVector3i& f) {
  const Eigen::RowVector3d a = P.row(f(0)), b = P.row(f(1)), c = P.row(f(2));
  return (b - a).cross(c - a);
}

}  // namespace

bool has_mouth_opening(const Mesh& face) {
  if (face.V.rows() < landmarks::kCount) return false;
  const std::vector<int> loop = border_loop_through(face.F, 14);
  for (int k = 15; k <= 21; ++k)
    if (std::find(loop.begin(), loop.end(), k) == loop.end()) return false;
  return true;
}

MouthInterior mouth_interior(const Mesh& neutral, int rings, double depth) {
  constexpr int kMouthCornerR = 14;  // landmarks-48.md: the mouth loop starts at the right corner
  if (neutral.V.rows() < landmarks::kCount || rings < 1 || !(depth > 0))
    throw Error("mouth interior: needs a face in template topology, at least one ring and a positive depth");
  MouthInterior m;
  m.loop = border_loop_through(neutral.F, kMouthCornerR);
  if (m.loop.size() < 3) throw Error("mouth interior: vertex 14 (mouth_corner_r) is on no border loop: not a face in template topology");
  const int L = int(m.loop.size());

  // The face's frame from its landmarks: the pocket goes back along -z, into the head.
  const landmarks::Landmarks lm = landmarks::template_landmarks(neutral.V);
  const Eigen::Matrix3d axes = landmarks::face_axes(lm[landmarks::index_of("eye_outer_r")].transpose(),
                                                    lm[landmarks::index_of("eye_outer_l")].transpose(),
                                                    lm[landmarks::index_of("nose_bridge")].transpose(),
                                                    lm[landmarks::index_of("chin")].transpose());
  const Eigen::RowVector3d back = -axes.col(2).transpose();
  const double width = (lm[landmarks::index_of("mouth_corner_l")] - lm[landmarks::index_of("mouth_corner_r")]).norm();

  // Rings 0..rings-1 shrink from the lip line towards its centroid (ring 0 is the lip line)
  // and recede along a quarter circle; the last vertex closes the back.
  const int C = L * rings + 1;
  m.B = Eigen::MatrixXd::Zero(C, L);
  m.D = Eigen::MatrixXd::Zero(C, 3);
  for (int r = 0; r < rings; ++r) {
    const double s = double(r) / rings, angle = s * std::numbers::pi / 2;
    const double shrink = 1 - 0.6 * s;  // towards the back the pocket narrows
    for (int i = 0; i < L; ++i) {
      m.B.row(r * L + i).setConstant((1 - shrink) / L);
      m.B(r * L + i, i) += shrink;
      m.D.row(r * L + i) = back * (depth * width * std::sin(angle));
    }
  }
  m.B.row(C - 1).setConstant(1.0 / L);
  m.D.row(C - 1) = back * (depth * width);

  std::vector<Eigen::Vector3i> tris;
  for (int r = 0; r + 1 < rings; ++r)
    for (int i = 0; i < L; ++i) {
      const int a = r * L + i, b = r * L + (i + 1) % L, c = (r + 1) * L + i, d = (r + 1) * L + (i + 1) % L;
      tris.emplace_back(a, b, d);
      tris.emplace_back(a, d, c);
    }
  for (int i = 0; i < L; ++i) tris.emplace_back((rings - 1) * L + i, (rings - 1) * L + (i + 1) % L, C - 1);
  m.F.resize(Eigen::Index(tris.size()), 3);
  for (std::size_t t = 0; t < tris.size(); ++t) m.F.row(Eigen::Index(t)) = tris[t].transpose();

  // Facing out of the mouth (towards a viewer in front), whichever way the lip loop runs.
  const Eigen::MatrixXd P = place_mouth_interior(m, neutral.V);
  Eigen::RowVector3d n = Eigen::RowVector3d::Zero();
  for (Eigen::Index t = 0; t < m.F.rows(); ++t)
    n += triangle_normal(P, m.F.row(t));
  if (n.dot(back) > 0) m.F.col(1).swap(m.F.col(2));
  return m;
}

Eigen::MatrixXd place_mouth_interior(const MouthInterior& m, const Eigen::MatrixXd& V) {
  Eigen::MatrixXd lip(Eigen::Index(m.loop.size()), 3);
  for (std::size_t i = 0; i < m.loop.size(); ++i) {
    if (m.loop[i] >= V.rows()) throw Error("mouth interior: the face has fewer vertices than the one it was made for");
    lip.row(Eigen::Index(i)) = V.row(m.loop[i]);
  }
  return m.B * lip + m.D;
}

}  // namespace facerig::rig
