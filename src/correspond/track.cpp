#include "correspond/track.h"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/error.h"
#include "correspond/lip_seam.h"
#include "geometry/laplacian.h"
#include "geometry/mesh_query.h"
#include "geometry/normals.h"
#include "geometry/topology.h"
#include "template/subdivide.h"
#include "template/template.h"

namespace facerig::correspond {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Conjugate gradients on A x = b (A symmetric positive definite, both triangles stored) from x,
// preconditioned by the factorization M of a nearby matrix. True when |b - A x| <= tol |b| within
// max_steps; x is then the answer, else untouched.
bool preconditioned_cg(const Eigen::SparseMatrix<double>& A, const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>& M,
                       const Eigen::VectorXd& b, Eigen::VectorXd& x_io, double tol, int max_steps) {
  const double stop = tol * b.norm();
  Eigen::VectorXd x = x_io, r = b - A * x;
  if (r.norm() <= stop) return true;
  Eigen::VectorXd z = M.solve(r), p = z;
  double rz = r.dot(z);
  for (int k = 0; k < max_steps; ++k) {
    const Eigen::VectorXd Ap = A * p;
    const double alpha = rz / p.dot(Ap);
    x += alpha * p;
    r -= alpha * Ap;
    if (r.norm() <= stop) {
      x_io = x;
      return true;
    }
    z = M.solve(r);
    const double rz_next = r.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  return false;
}

}  // namespace

TrackPrecomputation track_precomputation(const Eigen::MatrixXd& P0, const Eigen::MatrixXi& F, const std::string& steps,
                                         int node_steps_back, bool cotangent) {
  TrackPrecomputation pre;
  pre.P0 = P0;
  pre.F = F;
  const Eigen::Index n = P0.rows();
  // The levels of the subdivision: the nodes' triangles, and linear subdivision from them.
  const face_template::Template& tpl = face_template::facerig48_template();
  const int node_level = std::max(0, int(steps.size()) - std::max(0, node_steps_back));
  Eigen::MatrixXi Fl = tpl.F;
  int nl = tpl.vertex_count();
  Eigen::MatrixXi node_F;
  int nodes = 0;
  std::vector<std::vector<std::pair<int, double>>> rows;  // fine vertex -> (node, weight)
  for (int level = 0;; ++level) {
    if (level == node_level) {
      node_F = Fl, nodes = nl;
      rows.assign(std::size_t(nl), {});
      for (int i = 0; i < nl; ++i) rows[std::size_t(i)] = {{i, 1.0}};
    }
    if (level == int(steps.size())) break;
    const face_template::SubdivisionStep step = face_template::subdivision_step(Fl, nl);
    if (level >= node_level) {
      rows.resize(std::size_t(step.new_vertex_count()));
      for (Eigen::Index e = 0; e < step.edges.rows(); ++e) {
        std::vector<std::pair<int, double>> r;
        for (int end : {step.edges(e, 0), step.edges(e, 1)})
          for (const auto& [node, wgt] : rows[std::size_t(end)]) {
            auto it = std::find_if(r.begin(), r.end(), [&](const auto& q) { return q.first == node; });
            if (it == r.end()) r.emplace_back(node, 0.5 * wgt);
            else it->second += 0.5 * wgt;
          }
        rows[std::size_t(nl + e)] = std::move(r);
      }
    }
    Fl = step.F;
    nl = step.new_vertex_count();
  }
  if (nl != n || Fl.rows() != F.rows() || Fl != F)
    throw Error("tracking: the neutral is not the template subdivided by " + steps + " (" + std::to_string(n) +
                " vertices, " + std::to_string(F.rows()) + " triangles)");
  std::vector<Eigen::Triplet<double>> t;
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (const auto& [node, wgt] : rows[i]) t.emplace_back(int(i), node, wgt);
  pre.S.resize(n, nodes);
  pre.S.setFromTriplets(t.begin(), t.end());

  // The nodes' uniform Laplacian, and the fine vertices' mean edge lengths.
  t.clear();
  if (cotangent) {
    // Cotangent weights, each row normalised: a linear field has no Laplacian on a flat patch,
    // so the prior costs nothing for a locally affine motion and continues one over holes.
    std::vector<std::unordered_map<int, double>> wgt(static_cast<std::size_t>(nodes));
    for (Eigen::Index f = 0; f < node_F.rows(); ++f)
      for (int c = 0; c < 3; ++c) {
        const int i = node_F(f, c), j = node_F(f, (c + 1) % 3), k = node_F(f, (c + 2) % 3);
        const Eigen::Vector3d u = P0.row(i) - P0.row(k), v = P0.row(j) - P0.row(k);
        const double cot = u.dot(v) / std::max(u.cross(v).norm(), 1e-12);
        wgt[std::size_t(i)][j] += 0.5 * cot, wgt[std::size_t(j)][i] += 0.5 * cot;
      }
    for (int i = 0; i < nodes; ++i) {
      double sum = 0;
      for (const auto& [j, x] : wgt[std::size_t(i)]) sum += x;
      if (std::abs(sum) < 1e-12) continue;
      t.emplace_back(i, i, 1.0);
      for (const auto& [j, x] : wgt[std::size_t(i)]) t.emplace_back(i, j, -x / sum);
    }
  }
  Eigen::SparseMatrix<double> L(nodes, nodes);
  if (cotangent) L.setFromTriplets(t.begin(), t.end());
  else L = geometry::uniform_laplacian(node_F, nodes);
  pre.LtL = Eigen::SparseMatrix<double>(L.transpose()) * L;
  pre.mean_edge = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(n);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = F(f, c), b = F(f, (c + 1) % 3);
      const double len = (P0.row(a) - P0.row(b)).norm();
      pre.mean_edge[a] += len, pre.mean_edge[b] += len, count[a] += 1, count[b] += 1;
    }
  for (Eigen::Index i = 0; i < n; ++i)
    if (count[i] > 0) pre.mean_edge[i] /= count[i];

  // The pattern: full 3x3 blocks wherever the prior couples two nodes (which covers every pair
  // of nodes a fine vertex blends: they share a triangle).
  t.clear();
  for (int k = 0; k < pre.LtL.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(pre.LtL, k); it; ++it)
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) t.emplace_back(3 * int(it.row()) + r, 3 * int(it.col()) + q, 0.0);
  pre.H.resize(3 * nodes, 3 * nodes);
  pre.H.setFromTriplets(t.begin(), t.end());
  pre.H.makeCompressed();
  auto at = [&](int row, int col) {
    const int* begin = pre.H.innerIndexPtr() + pre.H.outerIndexPtr()[col];
    const int* end = pre.H.innerIndexPtr() + pre.H.outerIndexPtr()[col + 1];
    const int* p = std::lower_bound(begin, end, row);
    if (p == end || *p != row) throw Error("tracking: a fine vertex blends nodes that share no triangle");
    return int(p - pre.H.innerIndexPtr());
  };
  for (int k = 0; k < pre.LtL.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(pre.LtL, k); it; ++it)
      for (int d = 0; d < 3; ++d) pre.prior_at.push_back(at(3 * int(it.row()) + d, 3 * int(it.col()) + d));
  pre.pair_start.assign(std::size_t(n) + 1, 0);
  for (Eigen::Index i = 0; i < n; ++i) {
    pre.pair_start[std::size_t(i)] = int(pre.pair_at.size());
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator a(pre.S, i); a; ++a)
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator b(pre.S, i); b; ++b)
        for (int q = 0; q < 3; ++q) pre.pair_at.push_back(at(3 * int(a.col()), 3 * int(b.col()) + q));
  }
  pre.pair_start[std::size_t(n)] = int(pre.pair_at.size());
  {
    // The nodes' edges, for the as-rigid-as-possible term: each once, and where its 3x3 blocks
    // add into H (inside the prior's pattern: the Laplacian's square couples neighbours).
    std::vector<std::pair<int, int>> es;
    for (Eigen::Index f = 0; f < node_F.rows(); ++f)
      for (int c = 0; c < 3; ++c) {
        int a = node_F(f, c), b = node_F(f, (c + 1) % 3);
        if (a > b) std::swap(a, b);
        es.emplace_back(a, b);
      }
    std::sort(es.begin(), es.end());
    es.erase(std::unique(es.begin(), es.end()), es.end());
    pre.node_edges.resize(Eigen::Index(es.size()), 2);
    pre.edge_weight.resize(Eigen::Index(es.size()));
    for (std::size_t e = 0; e < es.size(); ++e)
      pre.edge_weight[Eigen::Index(e)] = std::max((P0.row(es[e].first) - P0.row(es[e].second)).squaredNorm(), 1e-12);
    if (!es.empty()) pre.edge_weight = pre.edge_weight.mean() * pre.edge_weight.cwiseInverse();
    for (std::size_t e = 0; e < es.size(); ++e) {
      const auto [a, b] = es[e];
      pre.node_edges(Eigen::Index(e), 0) = a, pre.node_edges(Eigen::Index(e), 1) = b;
      for (int d = 0; d < 3; ++d) {
        pre.edge_at.push_back(at(3 * a + d, 3 * a + d));
        pre.edge_at.push_back(at(3 * b + d, 3 * b + d));
        pre.edge_at.push_back(at(3 * a + d, 3 * b + d));
        pre.edge_at.push_back(at(3 * b + d, 3 * a + d));
      }
    }
  }
  return pre;
}

int fill_unseen(Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const std::vector<bool>& seen) {
  const Eigen::Index n = V.rows();
  std::vector<int> slot(static_cast<std::size_t>(n), -1);
  int unknowns = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    if (!seen[std::size_t(i)]) slot[std::size_t(i)] = unknowns++;
  if (unknowns == 0 || unknowns == n) return 0;
  const Eigen::SparseMatrix<double> L = geometry::uniform_laplacian(F, n);
  std::vector<Eigen::Triplet<double>> t;
  const Eigen::SparseMatrix<double> Q = Eigen::SparseMatrix<double>(L.transpose()) * L;
  // Q_UU X_U = -Q_UK X_K
  t.clear();
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(unknowns, V.cols());
  for (int k = 0; k < Q.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(Q, k); it; ++it) {
      const int r = slot[std::size_t(it.row())], c = slot[std::size_t(it.col())];
      if (r < 0) continue;
      if (c >= 0) t.emplace_back(r, c, it.value());
      else rhs.row(r) -= it.value() * V.row(it.col());
    }
  Eigen::SparseMatrix<double> A(unknowns, unknowns);
  A.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  if (solver.info() != Eigen::Success) return 0;  // an unseen patch with no seen vertex around it: left as it is
  const Eigen::MatrixXd X = solver.solve(rhs);
  for (Eigen::Index i = 0; i < n; ++i)
    if (slot[std::size_t(i)] >= 0) V.row(i) = X.row(slot[std::size_t(i)]);
  return unknowns;
}

std::vector<bool> seen_by_scan(const Eigen::MatrixXd& V, const geometry::MeshQuery& query, double tolerance) {
  // A point on the rim itself (on a border edge or at a border vertex) is where a vertex the
  // scan did not see collapses; one inside a triangle that touches the border is still skin.
  const geometry::Borders& rim = query.borders();
  auto on_rim = [&](const geometry::SurfacePoint& p) {
    int zeros = 0, last = -1;
    for (int k = 0; k < 3; ++k)
      if (p.bary[k] < 1e-6) ++zeros, last = k;
    if (zeros >= 2) {
      Eigen::Index k = 0;
      p.bary.maxCoeff(&k);
      return bool(rim.vertex[std::size_t(query.F()(p.face, int(k)))]);
    }
    return zeros == 1 && (rim.edge[std::size_t(p.face)] >> last & 1u) != 0;
  };
  std::vector<char> seen(static_cast<std::size_t>(V.rows()), 0);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, V.rows(), 512), [&](const auto& range) {
    for (Eigen::Index i = range.begin(); i != range.end(); ++i) {
      if (i < landmarks::kCount) {
        seen[std::size_t(i)] = 1;
        continue;
      }
      const auto c = query.closest_point(V.row(i).transpose(), tolerance);
      seen[std::size_t(i)] = c && !on_rim(*c);
    }
  });
  return {seen.begin(), seen.end()};
}

Eigen::VectorXd landmark_border_distance(const landmarks::Landmarks& lm, const geometry::MeshQuery& scan) {
  const auto edges = geometry::border_edges(scan.F(), scan.borders());
  Eigen::VectorXd d = Eigen::VectorXd::Constant(landmarks::kCount, std::numeric_limits<double>::infinity());
  for (int k = 0; k < landmarks::kCount; ++k) {
    const Eigen::Vector3d p = lm[k].transpose();
    for (const auto& [a, b] : edges) {
      const Eigen::Vector3d A = scan.V().row(a), B = scan.V().row(b);
      const double len2 = (B - A).squaredNorm();
      const double s = len2 > 0 ? std::clamp((p - A).dot(B - A) / len2, 0.0, 1.0) : 0.0;
      d[k] = std::min(d[k], (A + s * (B - A) - p).norm());
    }
  }
  return d;
}

CorrespondResult track(const TrackPrecomputation& pre, const Mesh& scan, const geometry::MeshQuery& query,
                       const landmarks::Landmarks& given, const TrackOptions& o, const std::string& source,
                       TrackReport* report_out) {
  const auto t_start = Clock::now();
  const Eigen::Index n = pre.P0.rows();
  if (n < landmarks::kCount || pre.F.rows() == 0)
    throw Error(source + ": tracking needs a corresponded neutral (at least 48 vertices and a triangle)");
  landmarks::check_on_surface(given, query, source);
  const double h = landmarks::face_size(given);
  TrackReport rep;
  CorrespondResult r;
  // Phase 0, closed lips parted where the skin parts, as in the neutral's correspondence: the
  // same skin at the mouth opening in every capture.
  landmarks::Landmarks lm = given;
  if (o.lip_seam) r.lips_into_seam = put_lips_in_seam(lm, query).moved;

  // Phase 1, what the scan can say: its normals and its border (holes, the edge of the view),
  // where a closest point is not the skin's point but only the last one seen.
  const Eigen::MatrixXd scan_fn = scan_face_normals(scan, query, lm);
  const std::vector<bool>& border_face = query.faces_touching_border();

  // Phase 2, how sure each landmark is: a contour point clicked on the scan's border is the last
  // point the scanner saw, not the same skin point as the neutral's, so it fades out near the
  // border. (The lips' and eyelids' points lie on borders of their own, the mouth and the eyes:
  // those are the skin's edges, and count in full.)
  const Eigen::VectorXd border_d = landmark_border_distance(lm, query);
  Eigen::VectorXd mu = Eigen::VectorXd::Constant(landmarks::kCount, o.landmark_weight);
  if (o.edge_clearance > 0)
    for (int k = 0; k < landmarks::kContourCount; ++k)
      mu[k] = o.landmark_weight * std::clamp(border_d[k] / (o.edge_clearance * h), 0.0, 1.0);
  rep.landmark_weight.assign(mu.data(), mu.data() + mu.size());
  // How much each landmark's weight decays down the schedule: not at all on open skin.
  Eigen::VectorXd decay = Eigen::VectorXd::Constant(landmarks::kCount, o.landmark_decay);
  if (o.keep_open_skin_landmarks)
    for (int k = 0; k < landmarks::kCount; ++k)
      if (landmarks::on_open_skin(k)) decay[k] = 0;

  // Phase 3, the head's motion: the neutral's landmark vertices onto the expression's landmarks
  // (robustly: the expression moved some of them), a start for the closest points.
  const Eigen::MatrixXd P0_lm = pre.P0.topRows(landmarks::kCount);
  const Eigen::MatrixXd L_lm = lm.P;
  const align::RobustFit head = align::robust_procrustes(P0_lm, L_lm, mu, 0.01 * h);
  rep.motion = head.T;
  const Eigen::MatrixXd X0 = head.T.apply(pre.P0);
  Eigen::MatrixXd X = X0;

  // Phase 4, non-rigid ICP from stiff to supple: Gauss-Newton on the nodes' displacement D
  // (#C by 3, X = X0 + S D), point-to-plane to the scan, landmarks, and the thin-plate prior.
  const Eigen::Index nodes = pre.S.cols();
  const double reach = o.max_distance * h;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd foot = Eigen::MatrixXd::Zero(n, 3), normal = Eigen::MatrixXd::Zero(n, 3);
  // Each vertex's closest point last time bounds this time's search: the old point is at most
  // its old distance plus the vertex's move away, so the search starts tight (the same answers,
  // sooner: Embree prunes by the radius, which started at the whole reach, 0.04 h, every round).
  Eigen::VectorXd found_at = Eigen::VectorXd::Constant(n, reach);  // last distance, or the reach
  Eigen::MatrixXd found_from = X;
  auto find_matches = [&] {
    const Eigen::MatrixXd N = vertex_normals(X, pre.F);
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, n, 256), [&](const auto& range) {
      for (Eigen::Index i = range.begin(); i != range.end(); ++i) {
        w[i] = 0;
        const double bound = std::min(reach, found_at[i] + (X.row(i) - found_from.row(i)).norm() + 1e-9 * h);
        const auto c = query.closest_point(X.row(i).transpose(), bound);
        found_at[i] = c ? c->distance : reach;
        found_from.row(i) = X.row(i);
        if (!c || border_face[std::size_t(c->face)]) continue;
        const Eigen::RowVector3d ns = scan_fn.row(c->face);
        if (ns.dot(N.row(i)) < o.min_normal_cos) continue;
        w[i] = 1;
        foot.row(i) = c->point.transpose();
        normal.row(i) = ns;
      }
    });
  };
  // The pattern is that of every vertex matched (unmatched ones add zeros): analysed once.
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  Eigen::SparseMatrix<double> H = pre.H;
  // The as-rigid-as-possible term's right-hand side (its matrix is fixed: added in assemble):
  // each node's rotation from its edges now against at rest (the local step), each edge's rest
  // vector turned by its two nodes' mean rotation, less the rest vector itself.
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(nodes, 3);
  const Eigen::Index n_edges = pre.node_edges.rows();
  Eigen::MatrixXd rest(n_edges, 3);  // the edges at rest: the neutral's, turned with the head
  for (Eigen::Index e = 0; e < n_edges; ++e) rest.row(e) = X0.row(pre.node_edges(e, 0)) - X0.row(pre.node_edges(e, 1));
  auto arap_rhs = [&] {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(3 * nodes);
    if (!(o.arap_weight > 0)) return g;
    // Each node's sum over its edges of rest now^T, in strain; an edge adds the same to both ends.
    std::vector<Eigen::Matrix3d> cov(static_cast<std::size_t>(nodes), Eigen::Matrix3d::Zero());
    for (Eigen::Index e = 0; e < n_edges; ++e) {
      const int a = pre.node_edges(e, 0), b = pre.node_edges(e, 1);
      const Eigen::Vector3d e0 = rest.row(e).transpose();
      const Eigen::Matrix3d c = pre.edge_weight[e] * e0 * (e0 + (D.row(a) - D.row(b)).transpose()).transpose();
      cov[std::size_t(a)] += c, cov[std::size_t(b)] += c;
    }
    std::vector<Eigen::Matrix3d> node_R(static_cast<std::size_t>(nodes));
    for (Eigen::Index i = 0; i < nodes; ++i) node_R[std::size_t(i)] = align::kabsch_rotation(cov[std::size_t(i)]);
    for (Eigen::Index e = 0; e < n_edges; ++e) {
      const int a = pre.node_edges(e, 0), b = pre.node_edges(e, 1);
      const double we = o.arap_weight * pre.edge_weight[e];
      const Eigen::Vector3d turn =
          (0.5 * (node_R[std::size_t(a)] + node_R[std::size_t(b)]) - Eigen::Matrix3d::Identity()) * rest.row(e).transpose();
      g.segment<3>(3 * a) += we * turn, g.segment<3>(3 * b) -= we * turn;
    }
    return g;
  };
  auto assemble = [&](double lambda, Eigen::VectorXd& g) {
    double* value = H.valuePtr();
    std::fill(value, value + H.nonZeros(), 0.0);
    g = Eigen::VectorXd::Zero(3 * nodes);
    if (o.arap_weight > 0)  // E = beta sum_e w_e |D_a - D_b - (R_e - I) e0|^2: a graph Laplacian
      for (Eigen::Index e = 0; e < n_edges; ++e) {
        const double we = o.arap_weight * pre.edge_weight[e];
        for (int d = 0; d < 3; ++d) {
          const int* at4 = pre.edge_at.data() + 12 * e + 4 * d;
          value[at4[0]] += we, value[at4[1]] += we, value[at4[2]] -= we, value[at4[3]] -= we;
        }
      }
    std::size_t e = 0;
    for (int k = 0; k < pre.LtL.outerSize(); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it(pre.LtL, k); it; ++it, ++e)
        for (int d = 0; d < 3; ++d) value[pre.prior_at[3 * e + std::size_t(d)]] += lambda * it.value();
    for (Eigen::Index i = 0; i < n; ++i) {
      // Per vertex the 3x3 weight: point-to-plane n n^T, a little point-to-point, the landmark.
      Eigen::Matrix3d Wi = Eigen::Matrix3d::Zero();
      Eigen::Vector3d bi = Eigen::Vector3d::Zero();
      const Eigen::Vector3d x0 = X0.row(i).transpose();
      if (w[i] > 0) {
        const Eigen::Vector3d nn = normal.row(i).transpose(), c = foot.row(i).transpose();
        const Eigen::Matrix3d Wd = w[i] * (nn * nn.transpose() + o.point_weight * Eigen::Matrix3d::Identity());
        Wi += Wd, bi += Wd * (c - x0);
      }
      if (i < landmarks::kCount) {
        const double mu_i = std::pow(lambda / o.stiffness.front(), decay[i]) * mu[i];
        Wi += mu_i * Eigen::Matrix3d::Identity();
        bi += mu_i * (L_lm.row(i).transpose() - x0);
      }
      if (Wi.isZero(0)) continue;
      const int* slot = pre.pair_at.data() + pre.pair_start[std::size_t(i)];
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator a(pre.S, i); a; ++a) {
        g.segment<3>(3 * a.col()) += a.value() * bi;
        for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator b(pre.S, i); b; ++b, slot += 3) {
          const double ab = a.value() * b.value();
          for (int q = 0; q < 3; ++q)  // column 3b+q holds rows 3a, 3a+1, 3a+2 in a row
            for (int row = 0; row < 3; ++row) value[slot[q] + row] += ab * Wi(row, q);
        }
      }
    }
  };
  double match_ms = 0, solve_ms = 0;
  bool analysed = false;
  Eigen::VectorXd d = Eigen::VectorXd::Zero(3 * nodes);
  for (double lambda : o.stiffness) {
    for (int it = 0; it < o.iterations_per_stiffness; ++it) {
      auto tp = Clock::now();
      find_matches();
      match_ms += ms_since(tp);
      tp = Clock::now();
      Eigen::VectorXd g;
      assemble(lambda, g);
      g += arap_rhs();  // the rotations of the last solve
      // Later iterations at one stiffness change the matrix only through the matches: the first
      // one's factorization preconditions conjugate gradients, from the last answer, in place of a
      // new factorization (a few steps to 1e-10; a factorization was a quarter of the time).
      if (!(it > 0 && o.reuse_factorization && preconditioned_cg(H, solver, g, d, 1e-10, 30))) {
        if (!analysed) solver.analyzePattern(H), analysed = true;
        solver.factorize(H);
        if (solver.info() != Eigen::Success)
          throw Error(source + ": the tracking system could not be solved (is the neutral's mesh degenerate?)");
        d = solver.solve(g);
      }
      D = d.reshaped(3, nodes).transpose();
      X = X0 + pre.S * D;
      solve_ms += ms_since(tp);
    }
  }
  rep.match_ms = match_ms, rep.solve_ms = solve_ms;
  find_matches();
  {
    double ss = 0;
    int m = 0;
    for (Eigen::Index i = 0; i < n; ++i)
      if (w[i] > 0) ss += std::pow((X.row(i) - foot.row(i)).dot(normal.row(i)), 2), ++m;
    rep.matched = m;
    rep.data_rms = m ? std::sqrt(ss / m) : 0.0;
  }

  // Phase 5, onto the scan: each vertex the scan sees moves along its normal only (the tracked
  // tangential position is the answer); the others keep the smooth continuation.
  const Eigen::MatrixXd N = vertex_normals(X, pre.F);
  std::vector<geometry::SurfacePoint> anchor(static_cast<std::size_t>(n));
  std::vector<int> outcome(static_cast<std::size_t>(n), 0);  // 1 along the normal, 2 closest point, 0 unseen
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, n, 256), [&](const auto& range) {
    for (Eigen::Index i = range.begin(); i != range.end(); ++i) {
      const Eigen::Vector3d p = X.row(i).transpose(), nv = N.row(i).transpose();
      const double along = o.snap_reach * pre.mean_edge[i];
      auto ok = [&](const geometry::SurfacePoint& s) {
        return !border_face[std::size_t(s.face)] && scan_fn.row(s.face).dot(nv.transpose()) >= o.min_normal_cos;
      };
      std::optional<geometry::SurfacePoint> best;
      for (double sign : {1.0, -1.0})
        if (auto hit = query.first_hit(p, sign * nv, 0, along); hit && ok(*hit) && (!best || hit->distance < best->distance))
          best = hit;
      if (best) {
        anchor[std::size_t(i)] = *best, outcome[std::size_t(i)] = 1;
        continue;
      }
      if (w[i] > 0)
        if (auto c = query.closest_point(p, along); c && ok(*c)) anchor[std::size_t(i)] = *c, outcome[std::size_t(i)] = 2;
    }
  });
  StepReport step;
  step.kind = 't';
  step.vertices = int(n);
  step.triangles = int(pre.F.rows());
  for (Eigen::Index i = 0; i < n; ++i) {
    const int oc = outcome[std::size_t(i)];
    if (oc > 0) X.row(i) = anchor[std::size_t(i)].point.transpose();
    step.projected += oc == 1;
    step.fallback += oc == 2;
    step.missed += oc == 0;
  }
  rep.snapped = step.projected + step.fallback;
  rep.unseen = step.missed;
  {
    const Eigen::MatrixXd& Pm = X0;
    for (Eigen::Index f = 0; f < pre.F.rows(); ++f) {
      auto face_normal = [&](const Eigen::MatrixXd& P) {
        const Eigen::Vector3d a = P.row(pre.F(f, 0)), b = P.row(pre.F(f, 1)), c = P.row(pre.F(f, 2));
        return Eigen::Vector3d((b - a).cross(c - a));
      };
      rep.flipped += face_normal(X).dot(face_normal(Pm)) < 0;
    }
  }
  step.flipped = step.flipped_before_repair = rep.flipped;
  step.project_ms = ms_since(t_start);
  r.steps.push_back(step);

  // Phase 6, texture coordinates and residual: from each vertex's point on the scan; a vertex
  // the scan does not see takes the nearest seen skin's.
  auto t = Clock::now();
  const bool uv = scan.has_uv();
  Eigen::MatrixXd TC = Eigen::MatrixXd::Zero(n, 2);
  std::vector<double> dist(static_cast<std::size_t>(n), 0.0);
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, n, 512), [&](const auto& range) {
    for (Eigen::Index i = range.begin(); i != range.end(); ++i) {
      geometry::SurfacePoint a = anchor[std::size_t(i)];
      if (outcome[std::size_t(i)] == 0) {
        auto c = query.closest_point(X.row(i).transpose(), h);
        if (!c) c = query.closest_point(X.row(i).transpose());
        if (!c) continue;
        dist[std::size_t(i)] = c->distance;
        a = *c;
      }
      if (uv)
        for (int k = 0; k < 3; ++k) TC.row(i) += a.bary[k] * scan.TC.row(scan.FTC(a.face, k));
    }
  });
  if (uv) {
    // Over a hole the colour camera usually still saw the skin (a laser shadow): continue the
    // texture coordinates smoothly from the seen vertices instead of smearing the rim's colour.
    std::vector<bool> seen(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) seen[std::size_t(i)] = outcome[std::size_t(i)] != 0;
    fill_unseen(TC, pre.F, seen);
  }
  r.residual = summarize(std::move(dist));
  r.residual_ms = ms_since(t);
  for (int k = 0; k < landmarks::kCount; ++k)
    r.landmark_residual_max = std::max(r.landmark_residual_max, (X.row(k) - lm.P.row(k)).norm());

  r.mesh.V = X;
  r.mesh.F = pre.F;
  if (uv) {
    r.mesh.TC = TC;
    r.mesh.FTC = pre.F;
    r.mesh.texture = scan.texture;
    r.mesh.texture_name = scan.texture_name;
  }
  r.mesh.units = scan.units;
  if (rep.matched < n / 2)
    r.warnings.push_back(source + ": only " + std::to_string(rep.matched) + " of " + std::to_string(n) +
                         " vertices found the scan while tracking the neutral onto it: does the scan show the same "
                         "face, and do its landmarks match the neutral's?");
  r.total_ms = ms_since(t_start);
  if (report_out) *report_out = std::move(rep);
  return r;
}

}  // namespace facerig::correspond
