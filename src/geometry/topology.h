// Connectivity of a triangle mesh, one function each (libigl's adjacency_list and
// boundary_facets): each vertex's ring of neighbours, and the borders (outline and holes).
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace facerig::geometry {

/// The neighbours of every vertex: rings[v] lists each vertex sharing an edge with v, once
/// per triangle side (an interior edge appears twice), in triangle order.
///
/// Inputs:
///   F  #F by 3 vertex ids
///   n_vertices  #V
/// Returns #V lists.
std::vector<std::vector<int>> vertex_rings(const Eigen::MatrixXi& F, Eigen::Index n_vertices);

/// The edges in one triangle only, and their vertices: a mesh's outline and holes.
struct Borders {
  std::vector<std::uint8_t> edge;  // #F: bit i set when the edge opposite corner i is a border
  std::vector<bool> vertex;        // #V: on a border edge
};

/// Inputs:
///   F  #F by 3 vertex ids
///   n_vertices  #V
Borders find_borders(const Eigen::MatrixXi& F, Eigen::Index n_vertices);

/// The triangles with a vertex on a border: a closest point on one of them may be the last point a
/// scanner saw rather than the skin's own (track.cpp, head_motion.cpp refuse such matches).
///
/// Inputs:
///   F  #F by 3 vertex ids
///   n_vertices  #V
/// Returns #F flags.
std::vector<bool> faces_touching_border(const Eigen::MatrixXi& F, Eigen::Index n_vertices);
/// The same from borders already found (a scan's, kept by its MeshQuery::borders()).
std::vector<bool> faces_touching_border(const Eigen::MatrixXi& F, const Borders& borders);

/// The border edges as vertex pairs, each once, in triangle order.
///
/// Inputs:
///   F  #F by 3 vertex ids
/// Returns #E pairs {u, v}, u -> v as the one triangle holding the edge winds it.
std::vector<std::array<int, 2>> border_edges(const Eigen::MatrixXi& F);
/// The same from borders already found by find_borders(F, ...).
std::vector<std::array<int, 2>> border_edges(const Eigen::MatrixXi& F, const Borders& borders);

}  // namespace facerig::geometry

namespace facerig::geometry {

/// The connected pieces of a mesh (vertices joined by a triangle's edges): a component id per
/// vertex, 0.. in order of each piece's first vertex; a vertex in no triangle is its own piece.
///
/// Inputs:
///   F  #F by 3 vertex ids
///   n_vertices  #V
/// Returns #V ids.
std::vector<int> connected_components(const Eigen::MatrixXi& F, Eigen::Index n_vertices);

}  // namespace facerig::geometry
