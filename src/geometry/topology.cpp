#include "geometry/topology.h"

#include <algorithm>
#include <unordered_map>

namespace facerig::geometry {

namespace {
std::uint64_t edge_key(int u, int v) {
  return (std::uint64_t(std::uint32_t(std::min(u, v))) << 32) | std::uint32_t(std::max(u, v));
}

std::unordered_map<std::uint64_t, int> edge_counts(const Eigen::MatrixXi& F) {
  std::unordered_map<std::uint64_t, int> count;
  count.reserve(std::size_t(F.rows()) * 2);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int i = 0; i < 3; ++i) ++count[edge_key(F(f, (i + 1) % 3), F(f, (i + 2) % 3))];
  return count;
}
}  // namespace

std::vector<std::vector<int>> vertex_rings(const Eigen::MatrixXi& F, Eigen::Index n_vertices) {
  std::vector<std::vector<int>> ring(static_cast<std::size_t>(n_vertices));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = F(f, c), b = F(f, (c + 1) % 3);
      ring[std::size_t(a)].push_back(b);
      ring[std::size_t(b)].push_back(a);
    }
  return ring;
}

Borders find_borders(const Eigen::MatrixXi& F, Eigen::Index n_vertices) {
  Borders b{std::vector<std::uint8_t>(std::size_t(F.rows()), 0), std::vector<bool>(std::size_t(n_vertices), false)};
  auto count = edge_counts(F);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int i = 0; i < 3; ++i) {
      const int u = F(f, (i + 1) % 3), v = F(f, (i + 2) % 3);
      if (count[edge_key(u, v)] != 1) continue;
      b.edge[std::size_t(f)] |= std::uint8_t(1u << i);
      b.vertex[std::size_t(u)] = b.vertex[std::size_t(v)] = true;
    }
  return b;
}

std::vector<bool> faces_touching_border(const Eigen::MatrixXi& F, Eigen::Index n_vertices) {
  const std::vector<bool> border_vertex = find_borders(F, n_vertices).vertex;
  std::vector<bool> out(static_cast<std::size_t>(F.rows()), false);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    out[std::size_t(f)] = border_vertex[std::size_t(F(f, 0))] || border_vertex[std::size_t(F(f, 1))] ||
                          border_vertex[std::size_t(F(f, 2))];
  return out;
}

std::vector<std::array<int, 2>> border_edges(const Eigen::MatrixXi& F) {
  auto count = edge_counts(F);
  std::vector<std::array<int, 2>> edges;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int i = 0; i < 3; ++i) {
      const int u = F(f, (i + 1) % 3), v = F(f, (i + 2) % 3);
      if (count[edge_key(u, v)] == 1) edges.push_back({u, v});
    }
  return edges;
}

}  // namespace facerig::geometry

namespace facerig::geometry {

std::vector<int> connected_components(const Eigen::MatrixXi& F, Eigen::Index n) {
  // Union-find with path halving.
  std::vector<int> parent(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) parent[std::size_t(i)] = int(i);
  auto find = [&](int a) {
    while (parent[std::size_t(a)] != a) a = parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
    return a;
  };
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 2; ++k) {
      const int a = find(F(f, k)), b = find(F(f, k + 1));
      if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
    }
  std::vector<int> id(static_cast<std::size_t>(n), -1), out(static_cast<std::size_t>(n));
  int next = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const int r = find(int(i));
    if (id[std::size_t(r)] < 0) id[std::size_t(r)] = next++;
    out[std::size_t(i)] = id[std::size_t(r)];
  }
  return out;
}

}  // namespace facerig::geometry
