// One subdivision step of a triangle mesh with boundaries: linear (midpoint) or Loop.
// The numbering of new vertices follows from the topology alone, never from positions,
// so the same template gives the same vertex ids on every scan.
#pragma once
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace facerig::face_template {

/// Topology of one 1-to-4 split. Old vertices keep their ids 0..n-1; the vertex of edge e
/// gets id n + e. Edges are numbered in order of first appearance walking the triangles
/// in order, corners (0,1), (1,2), (2,0).
struct SubdivisionStep {
  int old_vertex_count = 0;
  Eigen::MatrixXi F;       // #F' by 3, the refined triangles (4 per parent, CCW kept)
  Eigen::MatrixXi edges;   // #E by 4: endpoints a, b and opposite vertices c, d (d = -1 on a boundary)
  std::vector<std::vector<int>> neighbours;  // old vertex -> its old neighbours (ring order not needed)
  std::vector<bool> on_boundary;             // old vertex lies on a boundary loop
  std::vector<std::array<int, 2>> boundary_neighbours;  // the two boundary neighbours, or -1
  int new_vertex_count() const { return old_vertex_count + int(edges.rows()); }
};

/// The topology of splitting F (#F by 3, ids < vertex_count) once.
SubdivisionStep subdivision_step(const Eigen::MatrixXi& F, int vertex_count);

/// Positions after the step (#V' by 3) from V (#V by 3). Linear: old vertices stay, edge
/// vertices at midpoints. Loop: Loop's masks inside; on a boundary the cubic B-spline
/// masks (3/4, 1/8, 1/8 for vertices, 1/2, 1/2 for edges) so both loops stay smooth curves.
Eigen::MatrixXd subdivide_positions(const SubdivisionStep& step, const Eigen::MatrixXd& V, bool loop);

/// Counts of vertices and triangles after each step of `steps` ("llLL") from the template.
std::vector<std::array<int, 2>> subdivision_counts(const Eigen::MatrixXi& F, int vertex_count,
                                                   const std::string& steps);

}  // namespace facerig::face_template
