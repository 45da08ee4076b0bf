// Texture refinement of detected landmarks: the lip and eyelid points moved, along the face,
// to where the scan's registered texture shows the edge they stand for.
#pragma once
#include <Eigen/Core>

#include "core/mesh.h"
#include "geometry/mesh_query.h"
#include "landmarks/facerig48.h"

namespace facerig::reconstruct {

struct TextureRefinement {
  landmarks::Landmarks landmarks;                  // the points after refinement (on the scan)
  std::array<double, landmarks::kCount> moved{};   // how far each moved (scan units; 0: not refined)
  int refined = 0;                                 // points the texture moved
};

/// For the four outer lip points (iBUG 51, 53, 57, 59: the vermilion border), the strongest
/// change of redness along the face's up axis within `reach` of the geometric point (lip below
/// skin for the upper lip, above it for the lower); for the four eyelid points (eye_upper_*,
/// eye_lower_*), the darkest line (lashes, the lid's crease) along the up axis. A Gaussian
/// prior (sigma = `reach`) keeps each near the geometry, and a point moves only where the edge
/// stands out of the profile's noise. `axes` columns: the subject's left, up, out of the face,
/// in the scan's frame (DetectResult::face_axes); `scan` has texture coordinates and a texture
/// (else nothing moves). `reach` in scan units.
TextureRefinement refine_with_texture(const landmarks::Landmarks& detected, const Mesh& scan,
                                      const geometry::MeshQuery& surface, const Eigen::Matrix3d& axes, double reach);

}  // namespace facerig::reconstruct
