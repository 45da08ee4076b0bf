#include "geometry/topology.h"

#include <algorithm>

namespace facerig::geometry {

namespace {
// How many triangles hold each triangle's sides: #F by 3 counts, side i opposite corner i.
// Each undirected edge is filed under its smaller vertex (a counting sort into rows), so a count
// is a scan of one vertex's few entries: linear in #F. A hash map of 3 #F keys was a fifth of a
// tracked subject's CPU time (`perf record` of correspond --subject, about 25 calls on 75k-vertex scans).
std::vector<std::array<std::uint8_t, 3>> side_counts(const Eigen::MatrixXi& F, Eigen::Index n_vertices) {
  const std::size_t nv = std::size_t(n_vertices);
  std::vector<int> start(nv + 1, 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int i = 0; i < 3; ++i) ++start[std::size_t(std::min(F(f, (i + 1) % 3), F(f, (i + 2) % 3))) + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<int> other(std::size_t(start[nv])), fill(start.begin(), start.end() - 1);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int i = 0; i < 3; ++i) {
      const int u = F(f, (i + 1) % 3), v = F(f, (i + 2) % 3);
      other[std::size_t(fill[std::size_t(std::min(u, v))]++)] = std::max(u, v);
    }
  std::vector<std::array<std::uint8_t, 3>> count(std::size_t(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int i = 0; i < 3; ++i) {
      const int u = F(f, (i + 1) % 3), v = F(f, (i + 2) % 3), lo = std::min(u, v), hi = std::max(u, v);
      const auto b = other.begin() + start[std::size_t(lo)], e = other.begin() + start[std::size_t(lo) + 1];
      count[std::size_t(f)][std::size_t(i)] = std::uint8_t(std::min<std::ptrdiff_t>(std::count(b, e, hi), 255));
    }
  return count;
}

Eigen::Index vertex_bound(const Eigen::MatrixXi& F) { return F.size() ? Eigen::Index(F.maxCoeff()) + 1 : 0; }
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
  const auto count = side_counts(F, std::max(n_vertices, vertex_bound(F)));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int i = 0; i < 3; ++i) {
      if (count[std::size_t(f)][std::size_t(i)] != 1) continue;
      b.edge[std::size_t(f)] |= std::uint8_t(1u << i);
      b.vertex[std::size_t(F(f, (i + 1) % 3))] = b.vertex[std::size_t(F(f, (i + 2) % 3))] = true;
    }
  return b;
}

std::vector<bool> faces_touching_border(const Eigen::MatrixXi& F, const Borders& borders) {
  std::vector<bool> out(static_cast<std::size_t>(F.rows()), false);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    out[std::size_t(f)] = borders.vertex[std::size_t(F(f, 0))] || borders.vertex[std::size_t(F(f, 1))] ||
                          borders.vertex[std::size_t(F(f, 2))];
  return out;
}

std::vector<bool> faces_touching_border(const Eigen::MatrixXi& F, Eigen::Index n_vertices) {
  return faces_touching_border(F, find_borders(F, n_vertices));
}

std::vector<std::array<int, 2>> border_edges(const Eigen::MatrixXi& F, const Borders& borders) {
  std::vector<std::array<int, 2>> edges;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int i = 0; i < 3; ++i)
      if (borders.edge[std::size_t(f)] >> i & 1u) edges.push_back({F(f, (i + 1) % 3), F(f, (i + 2) % 3)});
  return edges;
}

std::vector<std::array<int, 2>> border_edges(const Eigen::MatrixXi& F) {
  return border_edges(F, find_borders(F, vertex_bound(F)));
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
