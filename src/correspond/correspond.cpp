#include "correspond/correspond.h"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "correspond/lip_seam.h"
#include "geometry/mesh_query.h"
#include "geometry/normals.h"
#include "geometry/topology.h"
#include "template/subdivide.h"
#include "template/template.h"

namespace facerig::correspond {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Where a vertex landed on the scan: the triangle and barycentric, or face -1.
struct Anchor {
  int face = -1;
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();
};

constexpr int kPinned = face_template::kLandmarkVertices;  // vertices 0..47 are the landmarks

// Steps are letters: l linear, L Loop.
void check_steps(const std::string& steps) {
  for (char c : steps)
    if (c != 'l' && c != 'L')
      throw Error("subdivision steps \"" + steps + "\": '" + std::string(1, c) + "' is neither l (linear) nor L (Loop)");
}

// Landmarks whose template triangles fold over cannot be subdivided into a sheet. One or two
// thin triangles at a mouth corner can tip over with landmark noise (a warning); many mean
// swapped or misplaced points (an error).
void check_folds(const face_template::Template& tpl, const landmarks::Landmarks& lm, const std::string& source,
                 std::vector<std::string>& warnings) {
  const Eigen::Vector3d forward = landmarks::face_axes(lm).row(2).transpose();  // out of the face
  std::string folded;
  int n_folded = 0;
  for (Eigen::Index f = 0; f < tpl.F.rows(); ++f) {
    const Eigen::Vector3d a = lm[tpl.F(f, 0)].transpose(), b = lm[tpl.F(f, 1)].transpose(),
                          c = lm[tpl.F(f, 2)].transpose();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.dot(forward) < 0) {
      folded += folded.empty() ? "" : "; ";
      for (int k = 0; k < 3; ++k)
        folded += std::string(k ? "-" : "") + std::string(landmarks::names()[tpl.F(f, k)]);
      ++n_folded;
    }
  }
  if (n_folded > 2)
    throw Error(source + ": landmarks fold the template over (left and right swapped, or points "
                         "misplaced) in the triangles " + folded);
  if (n_folded > 0)
    warnings.push_back(source + ": template triangle folds over at its landmarks: " + folded + " (check those points)");
}

// One 1-to-4 split (linear or Loop); the landmark vertices stay pinned on their landmarks.
face_template::SubdivisionStep subdivide_pinned(Eigen::MatrixXd& V, Eigen::MatrixXi& F, const landmarks::Landmarks& lm,
                                               bool loop) {
  face_template::SubdivisionStep step = face_template::subdivision_step(F, int(V.rows()));
  V = face_template::subdivide_positions(step, V, loop);
  F = step.F;
  for (int i = 0; i < kPinned; ++i) V.row(i) = lm.P.row(i);
  return step;
}

// How far a vertex may travel to the scan: `reach` times the mean length of its edges.
Eigen::VectorXd local_reach(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, double reach) {
  Eigen::VectorXd edge_sum = Eigen::VectorXd::Zero(V.rows()), edge_n = Eigen::VectorXd::Zero(V.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = F(f, c), b = F(f, (c + 1) % 3);
      const double len = (V.row(a) - V.row(b)).norm();
      edge_sum[a] += len, edge_n[a] += 1, edge_sum[b] += len, edge_n[b] += 1;
    }
  Eigen::VectorXd out(V.rows());
  for (Eigen::Index i = 0; i < V.rows(); ++i) out[i] = reach * (edge_n[i] > 0 ? edge_sum[i] / edge_n[i] : 1.0);
  return out;
}

// Each vertex casts two rays along +- its normal on the subdivided surface; the nearest hit
// whose scan normal agrees wins, else the closest scan point within reach facing the right way,
// else the vertex keeps its smooth position over the hole. Landmark vertices are only located.
void project_onto_scan(Eigen::MatrixXd& V, const Eigen::MatrixXd& before, const Eigen::MatrixXi& F,
                       const Eigen::VectorXd& reach,
                       const geometry::MeshQuery& query, const Eigen::MatrixXd& scan_fn, const CorrespondOptions& options,
                       double h, std::vector<Anchor>& anchors, StepReport& rep) {
  const Eigen::MatrixXd N = vertex_normals(before, F);  // of the surface just subdivided
  anchors.assign(std::size_t(V.rows()), Anchor{});
  std::vector<int> outcome(std::size_t(V.rows()), 0);  // 1 projected, 2 fallback, 3 missed
  std::vector<int> refused(std::size_t(V.rows()), 0);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, V.rows(), 256), [&](const auto& range) {
    for (Eigen::Index i = range.begin(); i != range.end(); ++i) {
      if (i < kPinned) {
        if (const auto c = query.closest_point(before.row(i).transpose(), 0.05 * h))
          anchors[std::size_t(i)] = {c->face, c->bary};
        continue;
      }
      const Eigen::Vector3d p = before.row(i).transpose(), n = N.row(i).transpose();
      std::optional<geometry::SurfacePoint> best;
      for (double sign : {1.0, -1.0}) {
        auto hit = query.first_hit(p, sign * n, 0, reach[i]);
        if (!hit) continue;
        if (scan_fn.row(hit->face).dot(n.transpose()) < options.min_normal_cos) {
          ++refused[std::size_t(i)];
          continue;
        }
        if (!best || hit->distance < best->distance) best = hit;
      }
      if (best) {
        V.row(i) = best->point.transpose();
        anchors[std::size_t(i)] = {best->face, best->bary};
        outcome[std::size_t(i)] = 1;
        continue;
      }
      const auto near = query.closest_point(p, reach[i]);
      if (near && scan_fn.row(near->face).dot(n.transpose()) >= options.min_normal_cos) {
        V.row(i) = near->point.transpose();
        anchors[std::size_t(i)] = {near->face, near->bary};
        outcome[std::size_t(i)] = 2;
      } else {
        outcome[std::size_t(i)] = 3;  // keep the smooth subdivided position over the hole
      }
    }
  });
  for (std::size_t i = kPinned; i < outcome.size(); ++i) {
    rep.projected += outcome[i] == 1;
    rep.fallback += outcome[i] == 2;
    rep.missed += outcome[i] == 3;
    rep.wrong_sheet += refused[i];
  }
}

// Triangles turned over by the projection (rays of neighbours reaching different sheets): their
// vertices relaxed to the mean of their neighbours and put back on the scan, a few rounds; what
// stays turned over is counted.
void repair_flips(Eigen::MatrixXd& V, const Eigen::MatrixXd& before, const Eigen::MatrixXi& F,
                  const Eigen::VectorXd& reach, const geometry::MeshQuery& query, std::vector<Anchor>& anchors,
                  StepReport& rep) {
  const std::vector<std::vector<int>> ring = geometry::vertex_rings(F, V.rows());
  auto flipped_faces = [&] {
    std::vector<Eigen::Index> out;
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      auto normal = [&](const Eigen::MatrixXd& P) {
        const Eigen::Vector3d a = P.row(F(f, 0)), b = P.row(F(f, 1)), c = P.row(F(f, 2));
        return Eigen::Vector3d((b - a).cross(c - a));
      };
      if (normal(V).dot(normal(before)) < 0) out.push_back(f);
    }
    return out;
  };
  std::vector<Eigen::Index> flipped = flipped_faces();
  rep.flipped_before_repair = int(flipped.size());
  for (int round = 0; round < 4 && !flipped.empty(); ++round) {
    std::vector<bool> touch(std::size_t(V.rows()), false);
    for (Eigen::Index f : flipped)
      for (int c = 0; c < 3; ++c) touch[std::size_t(F(f, c))] = true;
    const Eigen::MatrixXd old = V;
    for (Eigen::Index i = kPinned; i < V.rows(); ++i) {
      if (!touch[std::size_t(i)]) continue;
      const auto& nb = ring[std::size_t(i)];
      if (nb.empty()) continue;
      Eigen::RowVector3d m = Eigen::RowVector3d::Zero();
      for (int w : nb) m += old.row(w);
      m /= double(nb.size());
      if (const auto c = query.closest_point(m.transpose(), reach[i])) {
        V.row(i) = c->point.transpose();
        anchors[std::size_t(i)] = {c->face, c->bary};
      } else {
        V.row(i) = m;
        anchors[std::size_t(i)] = {};
      }
    }
    flipped = flipped_faces();
  }
  rep.flipped = int(flipped.size());
}

// Texture coordinates from the scan at each anchor (so the result shows the scan's texture), and
// each vertex's distance to the scan. Anchored vertices lie on the scan (0 by construction); only
// the others need a closest-point query. TC becomes #V by 2 (zeros without a scan texture).
std::vector<double> texture_and_distance(const Eigen::MatrixXd& V, const Mesh& scan, const geometry::MeshQuery& query,
                                         double h, const std::vector<Anchor>& anchors, Eigen::MatrixXd& TC) {
  const bool uv = scan.has_uv();
  TC = Eigen::MatrixXd::Zero(V.rows(), 2);
  std::vector<double> dist(std::size_t(V.rows()), 0.0);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, V.rows(), 512), [&](const auto& range) {
    for (Eigen::Index i = range.begin(); i != range.end(); ++i) {
      Anchor a = anchors[std::size_t(i)];
      if (a.face < 0 || i < kPinned) {
        // Bounded first (fast); an unbounded search only for vertices far off the scan.
        auto c = query.closest_point(V.row(i).transpose(), h);
        if (!c) c = query.closest_point(V.row(i).transpose());
        if (!c) continue;
        dist[std::size_t(i)] = c->distance;
        if (a.face < 0) a = Anchor{c->face, c->bary};
      }
      if (uv)
        for (int k = 0; k < 3; ++k) TC.row(i) += a.bary[k] * scan.TC.row(scan.FTC(a.face, k));
    }
  });
  return dist;
}

// Many vertices with no scan within reach: say which landmarks they cluster around.
void warn_uncovered(CorrespondResult& r, const Eigen::MatrixXd& V, const landmarks::Landmarks& lm,
                    const std::vector<Anchor>& anchors, const std::string& source) {
  const StepReport& last = r.steps.empty() ? StepReport{} : r.steps.back();
  if (last.vertices <= 0 || last.missed <= last.vertices / 10) return;
  std::array<int, landmarks::kCount> near{};
  for (Eigen::Index i = kPinned; i < V.rows(); ++i) {
    if (anchors[std::size_t(i)].face >= 0) continue;
    Eigen::Index best = 0;
    (lm.P.rowwise() - V.row(i)).rowwise().squaredNorm().minCoeff(&best);
    ++near[std::size_t(best)];
  }
  std::vector<int> order(landmarks::kCount);
  for (int k = 0; k < landmarks::kCount; ++k) order[std::size_t(k)] = k;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return near[std::size_t(a)] > near[std::size_t(b)]; });
  std::string where;
  for (int k = 0; k < 5 && near[std::size_t(order[std::size_t(k)])] > 0; ++k)
    where += (k ? ", " : "") + std::string(landmarks::names()[order[std::size_t(k)]]) + " (" +
             std::to_string(near[std::size_t(order[std::size_t(k)])]) + ")";
  r.warnings.push_back(source + ": " + std::to_string(last.missed) + " of " + std::to_string(last.vertices) +
                       " vertices found no scan within reach: does the scan cover the face inside the landmarks? "
                       "Most lie near " + where);
}

}  // namespace

CorrespondResult correspond(const Mesh& scan, const landmarks::Landmarks& lm,
                            const CorrespondOptions& options, const std::string& source) {
  const auto t0 = Clock::now();
  const geometry::MeshQuery query(scan.V, scan.F);
  const double bvh_ms = ms_since(t0);
  CorrespondResult r = correspond(scan, query, lm, options, source);
  r.bvh_ms = bvh_ms;
  r.total_ms += bvh_ms;
  return r;
}

CorrespondResult correspond(const Mesh& scan, const geometry::MeshQuery& query,
                            const landmarks::Landmarks& given, const CorrespondOptions& options,
                            const std::string& source) {
  const auto t_start = Clock::now();
  check_steps(options.steps);
  landmarks::check_on_surface(given, query, source);
  const face_template::Template& tpl = face_template::facerig48_template();
  CorrespondResult r;
  landmarks::Landmarks lm = given;
  if (options.lip_seam) r.lips_into_seam = put_lips_in_seam(lm, query).moved;
  check_folds(tpl, lm, source, r.warnings);
  const Eigen::MatrixXd scan_fn = scan_face_normals(scan, query, lm);
  const double h = landmarks::face_size(lm);

  // The template over the landmarks, then per step: split, pin the landmarks, project.
  Eigen::MatrixXd V(kPinned, 3);
  for (int i = 0; i < kPinned; ++i) V.row(i) = lm.P.row(i);
  Eigen::MatrixXi F = tpl.F;
  std::vector<Anchor> anchors;
  for (char kind : options.steps) {
    StepReport rep;
    rep.kind = kind;
    auto t = Clock::now();
    const face_template::SubdivisionStep step = subdivide_pinned(V, F, lm, kind == 'L');
    rep.vertices = int(V.rows());
    rep.triangles = int(F.rows());
    rep.subdivide_ms = ms_since(t);
    t = Clock::now();
    const Eigen::MatrixXd before = V;
    const Eigen::VectorXd reach = local_reach(V, F, options.reach);
    project_onto_scan(V, before, F, reach, query, scan_fn, options, h, anchors, rep);
    repair_flips(V, before, F, reach, query, anchors, rep);
    rep.project_ms = ms_since(t);
    r.steps.push_back(rep);
  }

  auto t = Clock::now();
  std::vector<double> dist = texture_and_distance(V, scan, query, h, anchors, r.mesh.TC);
  r.residual = summarize(std::move(dist));
  r.residual_ms = ms_since(t);
  for (int i = 0; i < kPinned; ++i) r.landmark_residual_max = std::max(r.landmark_residual_max, (V.row(i) - lm.P.row(i)).norm());

  r.mesh.V = V;
  r.mesh.F = F;
  if (scan.has_uv()) {
    r.mesh.FTC = F;
    r.mesh.texture = scan.texture;
    r.mesh.texture_name = scan.texture_name;
  } else {
    r.mesh.TC.resize(0, 2);
  }
  r.mesh.units = scan.units;
  warn_uncovered(r, V, lm, anchors, source);
  r.total_ms = ms_since(t_start);
  return r;
}

Eigen::MatrixXd scan_face_normals(const Mesh& scan, const geometry::MeshQuery& query, const landmarks::Landmarks& lm) {
  Eigen::MatrixXd N = geometry::face_normals(scan.V, scan.F);
  const Eigen::Vector3d forward = landmarks::face_axes(lm).row(2).transpose();  // out of the face
  const double h = landmarks::face_size(lm);
  double votes = 0;
  for (int i = 0; i < landmarks::kCount; ++i)
    if (const auto c = query.closest_point(lm[i].transpose(), 0.05 * h)) votes += N.row(c->face).dot(forward);
  if (votes < 0) N = -N;
  return N;
}

}  // namespace facerig::correspond
