// The plain triangle mesh every stage of facerig reads and writes.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/image.h"

namespace facerig {

/// A named per-vertex displacement (a glTF morph target, a rig shape).
struct MorphTarget {
  std::string name;
  Eigen::MatrixXd D;  // #V by 3 displacement of each vertex from the base shape
};

/// A triangle mesh. Vertex order is what the file gave: readers never merge or
/// reorder vertices, because correspondences live in vertex ids.
struct Mesh {
  Eigen::MatrixXd V;   // #V by 3 positions, in the units of the source
  Eigen::MatrixXi F;   // #F by 3 vertex ids per triangle, counter-clockwise seen from outside
  Eigen::MatrixXd TC;  // #TC by 2 texture coordinates (u right, v up, OBJ convention); may be empty
  Eigen::MatrixXi FTC; // #F by 3 ids into TC per triangle corner; empty when TC is empty
  Eigen::MatrixXd VC;  // #V by 3 vertex colours in [0,1]; may be empty
  Image texture;       // base-colour texture; may be empty
  std::string texture_name;            // file name of the texture where it came from one
  std::vector<MorphTarget> targets;    // morph targets, each #V by 3
  std::string units;                   // "mm", "cm", "dm", "m"; "" when the file does not say

  Eigen::Index vertex_count() const { return V.rows(); }
  Eigen::Index face_count() const { return F.rows(); }
  bool has_uv() const { return TC.rows() > 0; }
  /// True when every vertex has exactly one texture coordinate (FTC == F, TC #V by 2),
  /// the layout PLY and glTF store.
  bool has_per_vertex_uv() const;
};

/// Checks what every reader promises: at least one triangle, ids in range, finite
/// values, matching sizes. Throws facerig::Error "SOURCE: problem".
void validate_mesh(const Mesh& mesh, const std::string& source);

/// Per-vertex texture coordinates (#V by 2): TC itself when already per vertex,
/// else the coordinate of each vertex's first corner (seams take one side).
Eigen::MatrixXd per_vertex_uv(const Mesh& mesh);

/// Unit area-weighted vertex normals, #V by 3 (zero for unused vertices).
Eigen::MatrixXd vertex_normals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

/// Axis-aligned bounds: row 0 the minimum, row 1 the maximum corner (2 by 3).
Eigen::Matrix<double, 2, 3> bounds(const Eigen::MatrixXd& V);

/// Scale factor from a unit name ("mm", "cm", "dm", "m") to metres; throws for others.
double metres_per_unit(const std::string& units);

}  // namespace facerig
