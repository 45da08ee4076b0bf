#include "reconstruct/photo_texture.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "align/rigid.h"
#include "caricature/bake.h"
#include "geometry/mesh_query.h"
#include "geometry/nearest_points.h"
#include "landmarks/facerig48.h"

namespace facerig::reconstruct {

namespace {

// Bilinear sample of an image at continuous pixel coordinates (top-left pixel centre at
// (0.5, 0.5)), RGB in [0, 255]; clamps at the border.
Eigen::Vector3d sample(const Image& im, double u, double v) {
  const double x = std::clamp(u - 0.5, 0.0, double(im.width - 1)), y = std::clamp(v - 0.5, 0.0, double(im.height - 1));
  const int x0 = int(x), y0 = int(y), x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const double fx = x - x0, fy = y - y0;
  auto px = [&](int xx, int yy) {
    const std::uint8_t* p = im.at(xx, yy);
    return im.channels >= 3 ? Eigen::Vector3d(p[0], p[1], p[2]) : Eigen::Vector3d(p[0], p[0], p[0]);
  };
  return (1 - fx) * (1 - fy) * px(x0, y0) + fx * (1 - fy) * px(x1, y0) + (1 - fx) * fy * px(x0, y1) + fx * fy * px(x1, y1);
}

std::string mirrored_name(std::string_view name) {
  std::string s(name);
  for (std::size_t i = 0; i + 1 < s.size(); ++i)
    if (s[i] == '_' && (s[i + 1] == 'r' || s[i + 1] == 'l') && (i + 2 == s.size() || std::isdigit(static_cast<unsigned char>(s[i + 2])))) {
      s[i + 1] = s[i + 1] == 'r' ? 'l' : 'r';
      break;
    }
  return s;
}

}  // namespace

std::vector<int> mirror_vertices(const Eigen::MatrixXd& V) {
  // Reflect x, then align the reflected landmarks (named as their mirror partners) onto the
  // face's own: the result is the face's mirror image in its own frame, whatever that frame.
  Eigen::MatrixXd M = V;
  M.col(0) *= -1;
  Eigen::MatrixXd P(landmarks::kCount, 3), Q(landmarks::kCount, 3);
  for (int i = 0; i < landmarks::kCount; ++i) {
    const int j = landmarks::index_of(mirrored_name(landmarks::names()[std::size_t(i)]));
    P.row(i) = M.row(i);
    Q.row(i) = V.row(j < 0 ? i : j);
  }
  const align::RigidTransform T = align::weighted_procrustes(P, Q);
  const geometry::NearestPoints near(V);
  std::vector<int> out(std::size_t(V.rows()));
  for (Eigen::Index v = 0; v < V.rows(); ++v) out[std::size_t(v)] = int(near.nearest(T.apply(Eigen::Vector3d(M.row(v).transpose()))).first);
  return out;
}

PhotoTexture texture_from_photo(const Mesh& face, const Camera& camera, const Image& photo, const FaceFrame& frame,
                                const Mesh* mean_face, int size) {
  PhotoTexture out;
  const Eigen::Index nv = face.V.rows();
  // How well the camera saw each vertex: facing it (fading out at grazing angles) and not
  // hidden behind another part of the face (a ray towards the camera).
  const Eigen::MatrixXd N = vertex_normals(face.V, face.F);
  const geometry::MeshQuery query(face.V, face.F);
  const double span = (face.V.colwise().maxCoeff() - face.V.colwise().minCoeff()).norm();
  out.visibility.resize(nv);
  for (Eigen::Index v = 0; v < nv; ++v) {
    const Eigen::Vector3d X = face.V.row(v).transpose();
    const Eigen::Vector3d d = camera.towards_camera(X);
    const double facing = N.row(v).dot(d);
    double w = std::clamp((facing - 0.15) / 0.3, 0.0, 1.0);
    if (w > 0 && query.first_hit(X + d * 1e-3 * span, d, 0, 10 * span)) w = 0;
    const Eigen::Vector2d uv = camera.project(X);
    if (uv.x() < 0 || uv.y() < 0 || uv.x() > photo.width || uv.y() > photo.height) w = 0;
    out.visibility[v] = w;
  }
  const std::vector<int> mirror = mirror_vertices(face.V);

  // The layout: the face seen from the front of its own frame.
  Eigen::MatrixXd local = (face.V.rowwise() - frame.origin.transpose()) * frame.axes;
  out.uv = caricature::frontal_uv(local);

  // The fill colour: the mean face's texture where the model has one, else the median colour
  // of the best-seen vertices (skin, mostly).
  Eigen::MatrixXd mean_uv;
  const bool mean_tex = mean_face && !mean_face->texture.empty() && mean_face->has_uv();
  if (mean_tex) mean_uv = per_vertex_uv(*mean_face);
  Eigen::Vector3d median = Eigen::Vector3d::Constant(180);
  {
    std::array<std::vector<double>, 3> ch;
    for (Eigen::Index v = 0; v < nv; ++v)
      if (out.visibility[v] >= 1) {
        const Eigen::Vector2d uv = camera.project(face.V.row(v).transpose());
        const Eigen::Vector3d c = sample(photo, uv.x(), uv.y());
        for (int k = 0; k < 3; ++k) ch[std::size_t(k)].push_back(c[k]);
      }
    if (!ch[0].empty())
      for (int k = 0; k < 3; ++k) {
        auto& a = ch[std::size_t(k)];
        std::nth_element(a.begin(), a.begin() + long(a.size() / 2), a.end());
        median[k] = a[a.size() / 2];
      }
  }

  out.image.width = out.image.height = size;
  out.image.channels = 3;
  out.image.pixels.assign(std::size_t(size) * size * 3, 0);
  std::vector<std::uint8_t> covered(std::size_t(size) * size, 0);
  double n_seen = 0, n_mirror = 0, n_fill = 0, n_all = 0;
  for (Eigen::Index f = 0; f < face.F.rows(); ++f) {
    Eigen::Vector2d p[3];
    for (int j = 0; j < 3; ++j) p[j] = Eigen::Vector2d(out.uv(face.F(f, j), 0) * size, (1 - out.uv(face.F(f, j), 1)) * size);
    const int x0 = std::max(0, int(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()})))),
              x1 = std::min(size - 1, int(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()})))),
              y0 = std::max(0, int(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()})))),
              y1 = std::min(size - 1, int(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}))));
    const Eigen::Vector2d e1 = p[1] - p[0], e2 = p[2] - p[0];
    const double det = e1.x() * e2.y() - e1.y() * e2.x();
    if (std::abs(det) < 1e-12) continue;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d q = Eigen::Vector2d(x + 0.5, y + 0.5) - p[0];
        const double b1 = (q.x() * e2.y() - q.y() * e2.x()) / det, b2 = (e1.x() * q.y() - e1.y() * q.x()) / det;
        const double b0 = 1 - b1 - b2;
        if (b0 < -1e-6 || b1 < -1e-6 || b2 < -1e-6) continue;
        const Eigen::Vector3d b(b0, b1, b2);
        Eigen::Vector3d X = Eigen::Vector3d::Zero(), Xm = Eigen::Vector3d::Zero();
        double w = 0, wm = 0;
        Eigen::Vector2d muv = Eigen::Vector2d::Zero();
        for (int j = 0; j < 3; ++j) {
          const int v = face.F(f, j), m = mirror[std::size_t(v)];
          X += b[j] * face.V.row(v).transpose();
          Xm += b[j] * face.V.row(m).transpose();
          w += b[j] * out.visibility[v];
          wm += b[j] * out.visibility[m];
          if (mean_tex) muv += b[j] * mean_uv.row(v).transpose();
        }
        const Eigen::Vector2d pu = camera.project(X), pm = camera.project(Xm);
        const Eigen::Vector3d fill =
            mean_tex ? sample(mean_face->texture, muv.x() * mean_face->texture.width, (1 - muv.y()) * mean_face->texture.height) : median;
        const Eigen::Vector3d c = w * sample(photo, pu.x(), pu.y()) +
                                  (1 - w) * (wm * sample(photo, pm.x(), pm.y()) + (1 - wm) * fill);
        n_all += 1;
        n_seen += w;
        n_mirror += (1 - w) * wm;
        n_fill += (1 - w) * (1 - wm);
        std::uint8_t* px = out.image.at(x, y);
        for (int k = 0; k < 3; ++k) px[k] = std::uint8_t(std::clamp(std::lround(c[k]), 0L, 255L));
        covered[std::size_t(y) * size + x] = 1;
      }
  }
  // Bleed the face's colours a few texels past its edges, so filtering never reads black.
  for (int pass = 0; pass < 4; ++pass) {
    std::vector<std::uint8_t> next = covered;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        if (covered[std::size_t(y) * size + x]) continue;
        for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= size || yy >= size || !covered[std::size_t(yy) * size + xx]) continue;
          std::copy_n(out.image.at(xx, yy), 3, out.image.at(x, y));
          next[std::size_t(y) * size + x] = 1;
          break;
        }
      }
    covered.swap(next);
  }
  if (n_all > 0) {
    out.seen = n_seen / n_all;
    out.mirrored = n_mirror / n_all;
    out.filled = n_fill / n_all;
  }
  return out;
}

}  // namespace facerig::reconstruct
