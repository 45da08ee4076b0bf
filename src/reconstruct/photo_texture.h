// The texture of a face fitted to a photo: each texel of a frontal layout takes the photo's
// colour where the camera saw that point, else its mirror image's (the face is nearly
// symmetric), else the model's mean colour.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/image.h"
#include "core/mesh.h"
#include "reconstruct/fit.h"

namespace facerig::reconstruct {

/// For each vertex of a face in template topology (V #V by 3; vertices 0..47 are its
/// landmarks), the vertex nearest its mirror image: the face reflected, its landmark pairs
/// (the convention's _r and _l points) swapped and aligned back onto it.
std::vector<int> mirror_vertices(const Eigen::MatrixXd& V);

struct PhotoTexture {
  Image image;                 // size by size RGB, top row first
  Eigen::MatrixXd uv;          // #V by 2 per-vertex layout (u right, v up)
  Eigen::VectorXd visibility;  // #V in [0, 1]: how squarely and unoccluded the camera saw each vertex
  double seen = 0;             // share of the face's texels coloured from the photo directly
  double mirrored = 0;         // ... from the mirror point
  double filled = 0;           // ... from the mean colour
};

/// `face`: the fitted face (V, F in model frame); `camera`: the fitted camera of `photo`;
/// `mean_colour_face`: the model's mean with a texture, or nullptr (then the median colour
/// of the seen skin fills). `frame` orients the frontal layout.
PhotoTexture texture_from_photo(const Mesh& face, const Camera& camera, const Image& photo, const FaceFrame& frame,
                                const Mesh* mean_colour_face, int size = 1024);

}  // namespace facerig::reconstruct
