// Re-mapping a face's texture into another UV layout of the same mesh (a "bake"), so that
// textures of different scans can be averaged texel by texel.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/image.h"
#include "core/mesh.h"

namespace facerig::caricature {

struct BakedTexture {
  Image image;                      // width by height RGB
  std::vector<std::uint8_t> covered;  // width * height: 1 where a triangle of the face covers the texel
};

/// The texture of `face` (its TC/FTC and texture) drawn into the layout `uv` (#V by 2 per
/// vertex, u right, v up, in [0,1]) of the same triangles: each texel of a triangle in the new
/// layout takes the face's colour at the same barycentric point (bilinear). Throws when the
/// face has no texture or `uv` has the wrong size.
BakedTexture bake_texture(const Mesh& face, const Eigen::MatrixXd& uv, int width, int height);

/// A per-vertex layout for faces seen from the front: (x, y) of V scaled into [margin, 1-margin]
/// keeping the aspect (the template's faces are height fields from the front).
Eigen::MatrixXd frontal_uv(const Eigen::MatrixXd& V, double margin = 0.02);

}  // namespace facerig::caricature
