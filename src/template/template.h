// The facerig-48 template: 74 triangles over the 48 landmarks, an annulus with the face
// contour outside and the mouth opening inside (data/template/facerig48-template.json,
// compiled into the library).
#pragma once
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace facerig::face_template {

/// The template's landmark vertices: vertex i is landmark i of facerig-48.
inline constexpr int kLandmarkVertices = 48;
/// The template subdivided with the default steps llLL: every corresponded face, rig and
/// face model has these counts (docs/template.md).
inline constexpr int kSubdividedVertices = 9648;
inline constexpr int kSubdividedTriangles = 18944;

struct Template {
  Eigen::MatrixXi F;             // 74 by 3; vertex i is landmark i; CCW seen from the front
  std::vector<int> outer_loop;   // the 14 contour vertices, in order
  std::vector<int> mouth_loop;   // the 8 mouth-opening vertices, in order
  int vertex_count() const { return kLandmarkVertices; }
};

/// The template shipped with facerig.
const Template& facerig48_template();

/// Parses a template file; throws facerig::Error naming `source` and the problem.
Template parse_template(std::string_view json_text, const std::string& source);

/// Checks that F is a triangulated annulus on 48 vertices: 74 triangles, 122 edges, every
/// edge in one or two triangles, the boundary exactly the two loops, consistent orientation.
void validate_template(const Template& t, const std::string& source);

}  // namespace facerig::face_template
