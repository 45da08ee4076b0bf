#include "template/subdivide.h"

#include <cmath>
#include <numbers>
#include <string>
#include <unordered_map>

#include "core/error.h"

namespace facerig::face_template {

namespace {
std::uint64_t edge_key(int a, int b) {
  const auto lo = std::uint64_t(std::min(a, b)), hi = std::uint64_t(std::max(a, b));
  return (hi << 32) | lo;
}
}  // namespace

SubdivisionStep subdivision_step(const Eigen::MatrixXi& F, int n) {
  SubdivisionStep s;
  s.old_vertex_count = n;
  std::unordered_map<std::uint64_t, int> edge_of;
  edge_of.reserve(std::size_t(F.rows()) * 2);
  std::vector<std::array<int, 4>> edges;
  Eigen::MatrixXi corner_edge(F.rows(), 3);  // edge id opposite... of corner pair (c, c+1)
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = F(f, c), b = F(f, (c + 1) % 3), opp = F(f, (c + 2) % 3);
      auto [it, inserted] = edge_of.try_emplace(edge_key(a, b), int(edges.size()));
      if (inserted) {
        edges.push_back({a, b, opp, -1});
      } else {
        auto& e = edges[std::size_t(it->second)];
        if (e[3] != -1) throw Error("template: edge " + std::to_string(a) + "-" + std::to_string(b) +
                                    " is shared by more than two triangles");
        e[3] = opp;
      }
      corner_edge(f, c) = it->second;
    }
  s.edges.resize(Eigen::Index(edges.size()), 4);
  for (std::size_t e = 0; e < edges.size(); ++e)
    for (int k = 0; k < 4; ++k) s.edges(Eigen::Index(e), k) = edges[e][std::size_t(k)];

  // Four children per triangle: three corners, then the middle one.
  s.F.resize(4 * F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    const int ab = n + corner_edge(f, 0), bc = n + corner_edge(f, 1), ca = n + corner_edge(f, 2);
    s.F.row(4 * f + 0) << a, ab, ca;
    s.F.row(4 * f + 1) << ab, b, bc;
    s.F.row(4 * f + 2) << ca, bc, c;
    s.F.row(4 * f + 3) << ab, bc, ca;
  }

  s.neighbours.assign(std::size_t(n), {});
  s.on_boundary.assign(std::size_t(n), false);
  s.boundary_neighbours.assign(std::size_t(n), {-1, -1});
  for (const auto& e : edges) {
    s.neighbours[std::size_t(e[0])].push_back(e[1]);
    s.neighbours[std::size_t(e[1])].push_back(e[0]);
    if (e[3] == -1) {
      for (auto [v, w] : {std::pair{e[0], e[1]}, std::pair{e[1], e[0]}}) {
        s.on_boundary[std::size_t(v)] = true;
        auto& bn = s.boundary_neighbours[std::size_t(v)];
        if (bn[0] == -1) bn[0] = w;
        else if (bn[1] == -1) bn[1] = w;
        else throw Error("template: vertex " + std::to_string(v) + " lies on more than one boundary loop (non-manifold)");
      }
    }
  }
  return s;
}

Eigen::MatrixXd subdivide_positions(const SubdivisionStep& s, const Eigen::MatrixXd& V, bool loop) {
  const int n = s.old_vertex_count;
  Eigen::MatrixXd out(s.new_vertex_count(), 3);
  // Edge (odd) vertices.
  for (Eigen::Index e = 0; e < s.edges.rows(); ++e) {
    const int a = s.edges(e, 0), b = s.edges(e, 1), c = s.edges(e, 2), d = s.edges(e, 3);
    if (!loop || d < 0)
      out.row(n + e) = 0.5 * (V.row(a) + V.row(b));
    else
      out.row(n + e) = 0.375 * (V.row(a) + V.row(b)) + 0.125 * (V.row(c) + V.row(d));
  }
  // Old (even) vertices.
  for (int v = 0; v < n; ++v) {
    const auto& nb = s.neighbours[std::size_t(v)];
    if (!loop || nb.empty()) {
      out.row(v) = V.row(v);
    } else if (s.on_boundary[std::size_t(v)]) {
      const auto& bn = s.boundary_neighbours[std::size_t(v)];
      out.row(v) = 0.75 * V.row(v) + 0.125 * (V.row(bn[0]) + V.row(bn[1]));
    } else {
      // Loop's original weight: beta = (5/8 - (3/8 + cos(2 pi / k) / 4)^2) / k.
      const double k = double(nb.size());
      const double t = 0.375 + 0.25 * std::cos(2 * std::numbers::pi / k);
      const double beta = (0.625 - t * t) / k;
      Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
      for (int w : nb) sum += V.row(w);
      out.row(v) = (1 - k * beta) * V.row(v) + beta * sum;
    }
  }
  return out;
}

std::vector<std::array<int, 2>> subdivision_counts(const Eigen::MatrixXi& F, int vertex_count,
                                                   const std::string& steps) {
  std::vector<std::array<int, 2>> counts;
  Eigen::MatrixXi cur = F;
  int n = vertex_count;
  for (char c : steps) {
    if (c != 'l' && c != 'L') throw Error("steps: '" + std::string(1, c) + "' is not l (linear) or L (Loop)");
    const SubdivisionStep s = subdivision_step(cur, n);
    cur = s.F;
    n = s.new_vertex_count();
    counts.push_back({n, int(cur.rows())});
  }
  return counts;
}

}  // namespace facerig::face_template
