#include "caricature/bake.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace facerig::caricature {

namespace {
// Bilinear sample at (u, v), v up; clamped at the edges.
Eigen::Vector3d sample(const Image& im, double u, double v) {
  const double x = std::clamp(u, 0.0, 1.0) * im.width - 0.5, y = (1 - std::clamp(v, 0.0, 1.0)) * im.height - 0.5;
  const int x0 = std::clamp(int(std::floor(x)), 0, im.width - 1), y0 = std::clamp(int(std::floor(y)), 0, im.height - 1);
  const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const double fx = std::clamp(x - x0, 0.0, 1.0), fy = std::clamp(y - y0, 0.0, 1.0);
  auto px = [&](int xx, int yy) {
    const std::uint8_t* p = im.at(xx, yy);
    return im.channels >= 3 ? Eigen::Vector3d(p[0], p[1], p[2]) : Eigen::Vector3d(p[0], p[0], p[0]);
  };
  return (1 - fy) * ((1 - fx) * px(x0, y0) + fx * px(x1, y0)) + fy * ((1 - fx) * px(x0, y1) + fx * px(x1, y1));
}
}  // namespace

BakedTexture bake_texture(const Mesh& face, const Eigen::MatrixXd& uv, int width, int height) {
  if (face.texture.empty() || !face.has_uv()) throw Error("bake: the face has no texture");
  if (uv.rows() != face.V.rows() || uv.cols() != 2) throw Error("bake: the layout needs one (u, v) per vertex");
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192) throw Error("bake: texture size must be 1 to 8192");
  BakedTexture out;
  out.image.width = width;
  out.image.height = height;
  out.image.channels = 3;
  out.image.pixels.assign(std::size_t(width) * std::size_t(height) * 3, 0);
  out.covered.assign(std::size_t(width) * std::size_t(height), 0);
  const bool per_corner = face.FTC.rows() == face.F.rows();
  for (Eigen::Index f = 0; f < face.F.rows(); ++f) {
    // The triangle in texel coordinates of the new layout (y down).
    Eigen::Vector2d p[3], src[3];
    for (int c = 0; c < 3; ++c) {
      const Eigen::Index v = face.F(f, c);
      p[c] = {uv(v, 0) * width, (1 - uv(v, 1)) * height};
      const Eigen::Index t = per_corner ? face.FTC(f, c) : v;
      src[c] = face.TC.row(t).transpose();
    }
    const double area = (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
    if (std::abs(area) < 1e-12) continue;
    const int x0 = std::max(0, int(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}))));
    const int x1 = std::min(width - 1, int(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}))));
    const int y0 = std::max(0, int(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}))));
    const int y1 = std::min(height - 1, int(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        auto edge = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
          return (b - a).x() * (q - a).y() - (b - a).y() * (q - a).x();
        };
        const double w0 = edge(p[1], p[2]) / area, w1 = edge(p[2], p[0]) / area, w2 = edge(p[0], p[1]) / area;
        // A texel half a texel outside still counts, so neighbouring triangles leave no cracks.
        const double slack = -0.5 / std::max(1.0, std::sqrt(std::abs(area)));
        if (w0 < slack || w1 < slack || w2 < slack) continue;
        const Eigen::Vector2d s = w0 * src[0] + w1 * src[1] + w2 * src[2];
        const Eigen::Vector3d c = sample(face.texture, s.x(), s.y());
        std::uint8_t* o = out.image.at(x, y);
        for (int k = 0; k < 3; ++k) o[k] = std::uint8_t(std::clamp(std::lround(c[k]), 0L, 255L));
        out.covered[std::size_t(y) * std::size_t(width) + std::size_t(x)] = 1;
      }
  }
  return out;
}

Eigen::MatrixXd frontal_uv(const Eigen::MatrixXd& V, double margin) {
  const Eigen::RowVector2d lo = V.leftCols(2).colwise().minCoeff(), hi = V.leftCols(2).colwise().maxCoeff();
  const double span = std::max((hi - lo).maxCoeff(), 1e-12);
  const Eigen::RowVector2d centre = 0.5 * (lo + hi);
  Eigen::MatrixXd uv(V.rows(), 2);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    uv.row(i) = (V.row(i).head<2>() - centre) / span * (1 - 2 * margin) + Eigen::RowVector2d(0.5, 0.5);
  return uv;
}

}  // namespace facerig::caricature
