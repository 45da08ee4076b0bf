#include "geometry/mesh_query.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace facerig::geometry {

namespace {
// One Embree device for the process: creating one costs milliseconds and threads.
RTCDevice shared_device() {
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice(std::getenv("FACERIG_EMBREE_CONFIG") ? std::getenv("FACERIG_EMBREE_CONFIG") : "verbose=0");
    if (!d) throw Error("Embree: cannot create a device");
    return d;
  }();
  return device;
}
}  // namespace

struct MeshQuery::Scene {
  RTCScene scene = nullptr;
  ~Scene() {
    if (scene) rtcReleaseScene(scene);
  }
};

MeshQuery::MeshQuery(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F)
    : V_(V), F_(F), scene_(std::make_unique<Scene>()) {
  RTCDevice device = shared_device();
  scene_->scene = rtcNewScene(device);
  // Low quality builds several times faster; our few tens of thousands of queries per
  // scan do not earn back a better tree.
  rtcSetSceneBuildQuality(scene_->scene, RTC_BUILD_QUALITY_LOW);
  // Robust traversal: without it a ray can slip between two triangles along their shared edge.
  rtcSetSceneFlags(scene_->scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(V(i, k));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ib[3 * f + k] = static_cast<unsigned>(F(f, k));
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene_->scene);

  coordinate_scale_ = V.rows() ? V.cwiseAbs().maxCoeff() : 0.0;
}

MeshQuery::~MeshQuery() = default;

const Borders& MeshQuery::borders() const {
  std::call_once(borders_once_, [this] {
    borders_ = find_borders(F_, V_.rows());
    border_faces_ = geometry::faces_touching_border(F_, borders_);
  });
  return borders_;
}

const std::vector<bool>& MeshQuery::faces_touching_border() const {
  borders();
  return border_faces_;
}

const NearestPoints& MeshQuery::used_vertices() const {
  std::call_once(used_vertices_once_, [this] {
    std::vector<bool> used(std::size_t(V_.rows()), false);
    for (Eigen::Index f = 0; f < F_.rows(); ++f)
      for (int k = 0; k < 3; ++k) used[std::size_t(F_(f, k))] = true;
    Eigen::MatrixXd U(std::count(used.begin(), used.end(), true), 3);
    for (Eigen::Index i = 0, r = 0; i < V_.rows(); ++i)
      if (used[std::size_t(i)]) U.row(r++) = V_.row(i);
    used_vertices_ = std::make_unique<NearestPoints>(U);
  });
  return *used_vertices_;
}

std::optional<SurfacePoint> MeshQuery::first_hit(const Eigen::Vector3d& origin,
                                                 const Eigen::Vector3d& dir, double t_min,
                                                 double t_max) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(dir.x());
  rh.ray.dir_y = static_cast<float>(dir.y());
  rh.ray.dir_z = static_cast<float>(dir.z());
  rh.ray.tnear = static_cast<float>(t_min);
  rh.ray.tfar = std::isfinite(t_max) ? static_cast<float>(t_max)
                                     : std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xFFFFFFFF;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  SurfacePoint hit;
  hit.face = static_cast<int>(rh.hit.primID);
  const double u = rh.hit.u, v = rh.hit.v;
  hit.bary = Eigen::Vector3d(1 - u - v, u, v);
  hit.point = hit.bary[0] * V_.row(F_(hit.face, 0)).transpose() +
              hit.bary[1] * V_.row(F_(hit.face, 1)).transpose() +
              hit.bary[2] * V_.row(F_(hit.face, 2)).transpose();
  hit.distance = rh.ray.tfar;
  return hit;
}

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5: Voronoi regions of the triangle.
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) return {1, 0, 0};  // degenerate triangle
  const double v = vb / denom, w = vc / denom;
  return {1 - v - w, v, w};
}

namespace {
struct ClosestSearch {
  const Eigen::MatrixXd* V;
  const Eigen::MatrixXi* F;
  Eigen::Vector3d p;
  SurfacePoint best;
  double best_distance;
  double slack;  // Embree tests spheres in float: radii get this much room
};

bool closest_point_callback(RTCPointQueryFunctionArguments* args) {
  auto* s = static_cast<ClosestSearch*>(args->userPtr);
  const int f = static_cast<int>(args->primID);
  const Eigen::Vector3d a = s->V->row((*s->F)(f, 0)), b = s->V->row((*s->F)(f, 1)),
                        c = s->V->row((*s->F)(f, 2));
  const Eigen::Vector3d w = closest_point_on_triangle(s->p, a, b, c);
  const Eigen::Vector3d q = w[0] * a + w[1] * b + w[2] * c;
  const double d = (q - s->p).norm();
  if (d < s->best_distance) {
    s->best_distance = d;
    s->best.face = f;
    s->best.bary = w;
    s->best.point = q;
    s->best.distance = d;
    // Shrinking the radius lets Embree prune; the slack absorbs its float rounding.
    args->query->radius = static_cast<float>(d + s->slack);
    return true;
  }
  return false;
}
}  // namespace

std::optional<SurfacePoint> MeshQuery::closest_point(const Eigen::Vector3d& p,
                                                     double max_distance) const {
  // Float spacing at these coordinates: a radius below it can miss the very box holding p.
  const double slack = 8 * std::numeric_limits<float>::epsilon() * (coordinate_scale_ + p.cwiseAbs().maxCoeff());
  ClosestSearch search{&V_, &F_, p, {}, std::numeric_limits<double>::infinity(), slack};
  RTCPointQuery query;
  query.x = static_cast<float>(p.x());
  query.y = static_cast<float>(p.y());
  query.z = static_cast<float>(p.z());
  query.time = 0;
  // Embree prunes by the radius, so start tight: the nearest used vertex is on the surface.
  double radius = max_distance + slack;
  if (!std::isfinite(radius))
    if (auto [id, d2] = used_vertices().nearest(p); id >= 0) radius = std::sqrt(d2) + slack;
  query.radius = std::isfinite(radius) ? static_cast<float>(radius)
                                       : std::numeric_limits<float>::infinity();
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(scene_->scene, &query, &context, closest_point_callback, &search);
  if (search.best.face < 0 || search.best_distance > max_distance) return std::nullopt;
  return search.best;
}

}  // namespace facerig::geometry
