#include "sample/scanner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "geometry/mesh_query.h"
#include "sample/parallel.h"
#include "sample/random.h"

namespace facerig::sample {

namespace {

struct PixelHit {
  bool hit = false;
  double depth = 0;          // distance along the ray, noise included
  Eigen::Vector3d point;     // noisy position
  Eigen::Vector2d uv;        // material point of the true hit
};

// Interpolates a per-vertex quantity X (#V by k) at a surface point.
template <class Row>
Row at_hit(const Eigen::MatrixXd& X, const Eigen::MatrixXi& F, const geometry::SurfacePoint& s) {
  Row r = Row::Zero();
  for (int k = 0; k < 3; ++k) r += s.bary[k] * X.row(F(s.face, k)).transpose();
  return r;
}

// Linear [0, 1] to an 8-bit sRGB-like value (gamma 2.2), through a table.
std::uint8_t to_srgb_byte(double linear) {
  static const std::array<std::uint8_t, 4097> table = [] {
    std::array<std::uint8_t, 4097> t{};
    for (std::size_t i = 0; i < t.size(); ++i)
      t[i] = static_cast<std::uint8_t>(std::lround(255 * std::pow(double(i) / 4096, 1 / 2.2)));
    return t;
  }();
  return table[std::size_t(std::lround(std::clamp(linear, 0.0, 1.0) * 4096))];
}

// Lambert shading with a faint highlight from a point light.
double shade(const Eigen::Vector3d& normal, const Eigen::Vector3d& point, const Eigen::Vector3d& dir,
             const Eigen::Vector3d& light, double* highlight) {
  const Eigen::Vector3d n = normal.dot(dir) > 0 ? Eigen::Vector3d(-normal) : normal;
  const Eigen::Vector3d l = (light - point).normalized();
  const Eigen::Vector3d h = (l - dir).normalized();
  *highlight = 0.04 * std::pow(std::max(0.0, n.dot(h)), 24);
  return 0.16 + 0.74 * std::max(0.0, n.dot(l));
}

}  // namespace

Scan scan_surface(const geometry::MeshQuery& surface, const Eigen::MatrixXd& UV,
                  const Eigen::MatrixXd& albedo, const Camera& cam, const ScanSettings& set) {
  const Eigen::MatrixXd& V = surface.V();
  const Eigen::MatrixXi& F = surface.F();
  const int W = cam.width, H = cam.height;

  // One ray per pixel centre; Gaussian noise along the ray, from a per-pixel hash so
  // the result does not depend on the order pixels are visited in.
  std::vector<PixelHit> px(std::size_t(W) * H);
  parallel_for(std::ptrdiff_t(px.size()), [&](std::ptrdiff_t i) {
    const int r = int(i / W), c = int(i % W);
    const Eigen::Vector3d d = cam.ray(c + 0.5, r + 0.5);
    auto hit = surface.first_hit(cam.centre, d);
    // Embree's float traversal can slip between two triangles exactly on their shared edge:
    // look again a hair beside it rather than leave a one-pixel hole.
    if (!hit) hit = surface.first_hit(cam.centre, cam.ray(c + 0.5013, r + 0.5007));
    if (!hit) return;
    PixelHit& p = px[std::size_t(i)];
    p.hit = true;
    p.depth = hit->distance + set.noise_mm * normal_of(hash_of(set.noise_key, std::uint64_t(i)));
    p.point = cam.centre + p.depth * d;
    p.uv = at_hit<Eigen::Vector2d>(UV, F, *hit);
  });

  // Two triangles per 2x2 block of hit pixels without a depth jump; the mouth opening,
  // grazing sides and occlusions leave holes.
  auto hit_at = [&](int r, int c) -> const PixelHit& { return px[std::size_t(r) * W + c]; };
  std::vector<std::array<int, 4>> cells;
  cells.reserve(px.size());
  std::vector<int> vid(px.size(), -1);
  for (int r = 0; r + 1 < H; ++r)
    for (int c = 0; c + 1 < W; ++c) {
      const PixelHit* q[4] = {&hit_at(r, c), &hit_at(r, c + 1), &hit_at(r + 1, c), &hit_at(r + 1, c + 1)};
      if (!(q[0]->hit && q[1]->hit && q[2]->hit && q[3]->hit)) continue;
      double lo = q[0]->depth, hi = lo;
      for (const auto* p : q) lo = std::min(lo, p->depth), hi = std::max(hi, p->depth);
      if (hi - lo > set.max_jump_mm) continue;
      const int a = r * W + c;
      cells.push_back({a, a + 1, a + W, a + W + 1});
      for (int k : cells.back()) vid[std::size_t(k)] = 0;
    }
  // Vertices: the used hit pixels in row-major order.
  int n = 0;
  for (auto& v : vid)
    if (v == 0) v = n++;
  Scan scan;
  Mesh& m = scan.mesh;
  m.V.resize(n, 3);
  m.TC.resize(n, 2);
  scan.UV.resize(n, 2);
  scan.pixel.resize(n);
  for (std::size_t i = 0; i < px.size(); ++i) {
    const int k = vid[i];
    if (k < 0) continue;
    const int r = int(i / std::size_t(W)), c = int(i % std::size_t(W));
    m.V.row(k) = px[i].point.transpose();
    m.TC.row(k) << (c + 0.5) / W, 1 - (r + 0.5) / H;  // t up, as an OBJ's vt
    scan.UV.row(k) = px[i].uv.transpose();
    scan.pixel[k] = int(i);
  }
  // Top-left, bottom-left, top-right, and top-right, bottom-left, bottom-right: both
  // counter-clockwise seen from the camera (image y runs down).
  m.F.resize(Eigen::Index(cells.size()) * 2, 3);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const auto& q = cells[i];
    const int a = vid[std::size_t(q[0])], b = vid[std::size_t(q[1])], c = vid[std::size_t(q[2])],
              d = vid[std::size_t(q[3])];
    m.F.row(Eigen::Index(2 * i)) << a, c, b;
    m.F.row(Eigen::Index(2 * i + 1)) << b, c, d;
  }
  m.FTC = m.F;

  // The registered colour image: albedo at the hit's material point times Lambert
  // shading (plus a faint highlight) from a light beside the camera.
  const Eigen::MatrixXd N = vertex_normals(V, F);
  const int S = std::max(1, set.supersample);
  Image& img = m.texture;
  img.width = W * S;
  img.height = H * S;
  img.channels = 3;
  img.pixels.assign(std::size_t(img.width) * img.height * 3, 0);
  parallel_for(std::ptrdiff_t(img.width) * img.height, [&](std::ptrdiff_t i) {
    const int r = int(i / img.width), c = int(i % img.width);
    const Eigen::Vector3d d = cam.ray((c + 0.5) / S, (r + 0.5) / S);
    Eigen::Vector3d colour(0.075, 0.085, 0.11);  // background
    double spec = 0;
    auto hit = surface.first_hit(cam.centre, d);
    if (!hit) hit = surface.first_hit(cam.centre, cam.ray((c + 0.5013) / S, (r + 0.5007) / S));
    if (hit) {
      const Eigen::Vector3d nrm = at_hit<Eigen::Vector3d>(N, F, *hit).normalized();
      const double lit = shade(nrm, hit->point, d, set.light, &spec);
      colour = at_hit<Eigen::Vector3d>(albedo, F, *hit) * lit + Eigen::Vector3d::Constant(spec);
    } else if (const auto in_mouth = set.mouth ? set.mouth->first_hit(cam.centre, d) : std::nullopt) {
      colour = Eigen::Vector3d(0.09, 0.025, 0.025);
    }
    std::uint8_t* p = img.at(c, r);
    for (int k = 0; k < 3; ++k) p[k] = to_srgb_byte(colour[k]);
  });
  return scan;
}

}  // namespace facerig::sample
