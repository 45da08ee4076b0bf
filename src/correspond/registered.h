// Registered meshes: several meshes that share one vertex numbering (a model's modes, a
// modelling tool's shapes, registered captures). Once the template is corresponded to one of
// them, every other gives the same points of the face by its vertex ids: no drift at all.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "geometry/mesh_query.h"

namespace facerig::correspond {

/// Where each row of P (#P by 3, points on the mesh `surface` was built from) lies on it: the
/// closest point's triangle and barycentric weights. Throws when a point finds none.
std::vector<geometry::SurfacePoint> locate_on(const geometry::MeshQuery& surface, const Eigen::MatrixXd& P);

/// The same points on another mesh with the same vertex numbering as the located one: each
/// row sum_j bary_j * V(F(face, j)), #points by 3. F: the located mesh's triangles.
Eigen::MatrixXd carry_points(const std::vector<geometry::SurfacePoint>& at, const Eigen::MatrixXi& F,
                             const Eigen::MatrixXd& V);

}  // namespace facerig::correspond
