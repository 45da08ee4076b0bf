// Ray casts and closest-point queries against a triangle mesh (Embree 3 BVH).
#pragma once
#include <Eigen/Core>
#include <memory>
#include <mutex>
#include <limits>
#include <optional>

#include "geometry/nearest_points.h"
#include "geometry/topology.h"

namespace facerig::geometry {

/// A point on a mesh: the triangle, its barycentric coordinates and the position.
struct SurfacePoint {
  int face = -1;
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();  // weights of F(face, 0..2)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double distance = 0;  // ray parameter (ray casts) or distance to the query point
};

/// Builds the BVH once; queries are const and may run from several threads.
/// The mesh is copied, so the query outlives the matrices it was built from.
class MeshQuery {
 public:
  /// V #V by 3 positions, F #F by 3 triangles (ids in range; checked by the caller).
  MeshQuery(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);
  ~MeshQuery();
  MeshQuery(const MeshQuery&) = delete;
  MeshQuery& operator=(const MeshQuery&) = delete;

  /// First hit of the ray origin + t * dir with t in [t_min, t_max]; dir need not be unit
  /// (distance is then in units of |dir|). Both faces of a triangle are hit.
  std::optional<SurfacePoint> first_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                        double t_min = 0,
                                        double t_max = std::numeric_limits<double>::infinity()) const;

  /// Closest point of the surface to p, searching no farther than max_distance. A finite
  /// bound is fastest; an infinite one first finds the nearest vertex (a kd-tree built on
  /// the first such call).
  std::optional<SurfacePoint> closest_point(
      const Eigen::Vector3d& p, double max_distance = std::numeric_limits<double>::infinity()) const;

  const Eigen::MatrixXd& V() const { return V_; }
  const Eigen::MatrixXi& F() const { return F_; }

  /// The mesh's borders (find_borders of F), found on the first call and kept: a scan's
  /// outline and holes, which every stage that matches against it asks for.
  const Borders& borders() const;
  /// The triangles with a vertex on a border (faces_touching_border), kept likewise.
  const std::vector<bool>& faces_touching_border() const;

 private:
  Eigen::MatrixXd V_;
  Eigen::MatrixXi F_;
  struct Scene;
  std::unique_ptr<Scene> scene_;
  // Vertices used by a face: the nearest one bounds the search radius of closest_point.
  // Built lazily: many users only ever ask bounded queries.
  mutable std::unique_ptr<NearestPoints> used_vertices_;
  mutable std::once_flag used_vertices_once_;
  mutable Borders borders_;
  mutable std::vector<bool> border_faces_;
  mutable std::once_flag borders_once_;
  const NearestPoints& used_vertices() const;
  double coordinate_scale_ = 0;  // largest |coordinate|, for float rounding margins
};

/// Closest point on triangle (a, b, c) to p; returns barycentric weights of a, b, c.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace facerig::geometry
