// A simulated range scanner: a pinhole camera in front of the face casts one ray per
// pixel onto a finely triangulated surface, keeps the first hits (with depth noise) as
// vertices and joins neighbouring pixels into triangles, and renders the registered
// colour image that becomes the scan's texture.
#pragma once
#include <Eigen/Core>
#include <cstdint>

#include "core/mesh.h"

namespace facerig::geometry {
class MeshQuery;
}

namespace facerig::sample {

/// Pinhole camera at `centre` looking along -z, x right, y up; pixel (0, 0) is the top
/// left one and pixel centres lie at half-integer image coordinates.
struct Camera {
  Eigen::Vector3d centre{0, 10, 1000};
  double focal = 1000 / 0.6;  // pixels: 0.6 mm per pixel at z = 0
  int width = 300, height = 380;
  /// Unit direction of the ray through image point (x, y) (pixels, y down).
  Eigen::Vector3d ray(double x, double y) const {
    return Eigen::Vector3d((x - 0.5 * width) / focal, -(y - 0.5 * height) / focal, -1).normalized();
  }
};

struct ScanSettings {
  double noise_mm = 0.15;     // sigma of the depth noise along each ray
  double max_jump_mm = 5;     // no triangle joins pixels whose depths differ more
  int supersample = 2;        // texture pixels per scan pixel along each axis
  std::uint64_t noise_key = 0;  // seeds the per-pixel noise
  Eigen::Vector3d light{180, 260, 1000};  // point light near the camera (mm)
  // Drawn (dark) where a colour ray passes the face: the inside of the mouth. Colour
  // only: the scanner records no geometry there, as real ones do not.
  const geometry::MeshQuery* mouth = nullptr;
};

/// A scan: the mesh (texture coordinates per vertex, texture image) and, per vertex, the
/// material point the ray hit and the pixel it came from.
struct Scan {
  Mesh mesh;                // V #V by 3, F #F by 3, TC #V by 2 (FTC = F), texture
  Eigen::MatrixXd UV;       // #V by 2 material coordinates (u, v) of each vertex's hit
  Eigen::VectorXi pixel;    // #V pixel index row * width + column
};

/// Scans the surface held by `surface` (triangles counter-clockwise seen from the camera)
/// whose vertices carry material coordinates UV (#V by 2) and colours albedo (#V by 3,
/// linear RGB in [0, 1]).
Scan scan_surface(const geometry::MeshQuery& surface, const Eigen::MatrixXd& UV,
                  const Eigen::MatrixXd& albedo, const Camera& camera, const ScanSettings& settings);

}  // namespace facerig::sample
