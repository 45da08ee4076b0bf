// Where the 68 iBUG points lie on the template (a triangle and barycentric weights of the
// 9648-vertex mesh), so that 2D landmarks of a photo can be matched to a model's surface.
#pragma once
#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geometry/mesh_query.h"

namespace facerig::reconstruct {

/// A fixed point of the template's surface: triangle `face` of the subdivided template and
/// the weights of its three corners.
struct TemplatePoint {
  int face = -1;
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();
  /// The point on a mesh of template topology (V #V by 3, F its triangles).
  Eigen::RowVector3d on(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F) const;
};

/// points[k] is iBUG number k + 1; empty where the source did not say.
using IbugLayout = std::array<std::optional<TemplatePoint>, 68>;

/// The layout shipped with facerig (data/template/ibug68.json, compiled in): ICT-FaceKit's
/// 68 landmark vertices located on its template correspondence (tools/make-ibug68-layout.sh).
const IbugLayout& template_ibug68();

/// The jaw-outline points that move along the jaw as the head turns (landmark marching), iBUG
/// numbers: data/template/ibug68.json's "contour" (compiled in), right side then left.
struct IbugContour {
  std::vector<int> right, left;
  /// Whether iBUG point `number` is one of them.
  bool contains(int number) const;
};
const IbugContour& template_contour();

/// `source_points[k]` (68 rows; NaN rows are skipped) located on `template_surface`, the
/// template corresponded onto the same source (so in the source's frame).
IbugLayout locate_ibug68(const geometry::MeshQuery& template_surface, const Eigen::MatrixX3d& source_points);

/// Missing points of `layout` taken from template_ibug68().
IbugLayout completed(const IbugLayout& layout);

/// {"k": {"face": f, "bary": [a, b, c]}, ...} keyed by iBUG number, the missing ones left out
/// (glTF extras cannot hold nulls), and back (throws naming `source`).
nlohmann::json ibug68_to_json(const IbugLayout& layout);
IbugLayout ibug68_from_json(const nlohmann::json& j, const std::string& source);

}  // namespace facerig::reconstruct
