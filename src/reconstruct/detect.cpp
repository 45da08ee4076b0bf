#include "reconstruct/detect.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string_view>
#include <unordered_map>

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include "core/error.h"
#include "geometry/laplacian.h"
#include "geometry/nearest_points.h"
#include "geometry/normals.h"
#include "geometry/topology.h"
#include "landmarks/ibug68.h"
#include "reconstruct/fit.h"

namespace facerig::reconstruct {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

using geometry::Borders;
using geometry::find_borders;

// What the fit asks of the scan: closest points, its unit face normals, where it ends (its
// outline and holes such as the eye sockets, nostrils and mouth, where a scanner records
// nothing; a model vertex whose closest scan point lies on that edge is off the scan, and a
// match there would drag the model towards the rim), and a kd-tree of its vertices for the
// many cheap queries of the coarse search.
// How rough the scan is on its own: the median distance, along the vertex normal, of a vertex
// from the mean of its ring (interior vertices with five or more neighbours). On a smooth
// surface sampled finely this is the scanner's noise (about 0.6 sigma): sim-dev's scans 0.12,
// the sample scans 0.08 (scan units, mm). N: the unit vertex normals.
double scan_roughness(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& N) {
  const std::vector<std::vector<int>> rings = geometry::unique_rings(F, V.rows());
  std::vector<double> d;
  d.reserve(std::size_t(V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const auto& r = rings[std::size_t(i)];
    if (r.size() < 5 || N.row(i).squaredNorm() == 0) continue;
    Eigen::RowVector3d m = Eigen::RowVector3d::Zero();
    for (int j : r) m += V.row(j);
    d.push_back(std::abs((V.row(i) - m / double(r.size())).dot(N.row(i))));
  }
  return d.empty() ? 0.0 : median(d);
}

struct ScanView {
  const geometry::MeshQuery& surface;
  Eigen::MatrixXd normal;            // #F by 3
  std::vector<std::uint8_t> edge;    // per face: bit i set when the edge opposite corner i is a border
  std::vector<bool> border_vertex;   // per vertex
  std::vector<bool> in_face;          // per vertex: used by a face (the rest is not the scan)
  std::vector<Eigen::Index> used;    // every third vertex in a face (rows of `nearest`)
  std::unique_ptr<geometry::NearestPoints> nearest;
  // Every third of `used` (every ninth vertex), for the coarse search's rigid ICP: its poses are
  // refined by the joint fit, and a sparser tree answers its far queries faster (coarse search
  // 110 -> 90 ms on ict-s001's neutral; on sim-dev's 64 detections the own-model mean 0.864 ->
  // 0.858 mm, every verdict the same).
  std::vector<Eigen::Index> coarse;
  std::unique_ptr<geometry::NearestPoints> coarse_nearest;
  std::vector<Eigen::Index> sample;  // every 15th vertex off the border, for scan-to-model matches
  Eigen::MatrixXd sample_normal;     // their unit normals (area-weighted)
  Eigen::MatrixXd used_normal;       // unit vertex normals of `used` (rows of `nearest`)
  std::vector<int> piece;            // per vertex: its connected piece of the scan
  double roughness = 0;              // the scan's own: see scan_roughness
  const Eigen::MatrixXd& V() const { return surface.V(); }

  explicit ScanView(const geometry::MeshQuery& s) : surface(s) {
    const Eigen::MatrixXd& V = s.V();
    const Eigen::MatrixXi& F = s.F();
    normal = geometry::face_normals(V, F);
    Borders borders = find_borders(F, V.rows());
    edge = std::move(borders.edge);
    border_vertex = std::move(borders.vertex);
    in_face.assign(std::size_t(V.rows()), false);
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int i = 0; i < 3; ++i) in_face[std::size_t(F(f, i))] = true;
    for (Eigen::Index v = 0, n = 0; v < V.rows(); ++v)
      if (in_face[std::size_t(v)] && n++ % 3 == 0) used.push_back(v);
    auto tree_of = [&](const std::vector<Eigen::Index>& ids) {
      Eigen::MatrixXd P(Eigen::Index(ids.size()), 3);
      for (std::size_t i = 0; i < ids.size(); ++i) P.row(Eigen::Index(i)) = V.row(ids[i]);
      return std::make_unique<geometry::NearestPoints>(P);
    };
    nearest = tree_of(used);
    for (std::size_t i = 0; i < used.size(); i += 3) coarse.push_back(used[i]);
    coarse_nearest = tree_of(coarse);
    const Eigen::MatrixXd vertex_normal = geometry::vertex_normals(V, F);  // unit; zero where unused
    used_normal.resize(Eigen::Index(used.size()), 3);
    for (std::size_t i = 0; i < used.size(); ++i) used_normal.row(Eigen::Index(i)) = vertex_normal.row(used[i]);
    for (std::size_t i = 0; i < used.size(); i += 5)
      if (!border_vertex[std::size_t(used[i])] && vertex_normal.row(used[i]).norm() > 0) sample.push_back(used[i]);
    sample_normal.resize(Eigen::Index(sample.size()), 3);
    for (std::size_t i = 0; i < sample.size(); ++i) sample_normal.row(Eigen::Index(i)) = vertex_normal.row(sample[i]);
    roughness = scan_roughness(V, F, vertex_normal);
    piece = geometry::connected_components(F, V.rows());
  }
  bool on_border(const geometry::SurfacePoint& sp) const {
    constexpr double eps = 1e-6;
    int zeros = 0, corner = -1;
    for (int i = 0; i < 3; ++i)
      if (sp.bary[i] < eps) ++zeros;
      else corner = i;
    if (zeros >= 2) return border_vertex[std::size_t(surface.F()(sp.face, corner))];
    for (int i = 0; i < 3; ++i)
      if (sp.bary[i] < eps && (edge[std::size_t(sp.face)] >> i & 1u)) return true;
    return false;
  }
};

struct Matches {
  std::vector<int> row;        // row of the queried points that matched
  Eigen::MatrixXd target;      // closest scan point per match
  Eigen::MatrixXd normal;      // the scan's normal there (exact matches only)
  double rms = 1e300;          // of the kept matches
  double score = 1e300;        // rms charged for what was dropped (few matches fit anything)
};

// The trim's distance over the found distances (d >= 0; -1: none): max(factor median, 1 mm)
// (scan units; `unit` = 1 mm), and how many were found.
std::pair<double, std::size_t> trim_cut(const std::vector<double>& d, double factor, double unit) {
  std::vector<double> found;
  for (double x : d)
    if (x >= 0) found.push_back(x);
  return {std::max(factor * median(found), 1.0 * unit), found.size()};
}

// Keeps the matches no farther than the trim's cut.
void trim(Matches& m, const std::vector<double>& d, const Eigen::MatrixXd& Q, const Eigen::MatrixXd* N, double unit,
          double factor = 2.5) {
  const auto [cut, found] = trim_cut(d, factor, unit);
  if (found < 50) return;
  std::vector<Eigen::Index> keep;
  double ss = 0;
  for (std::size_t k = 0; k < d.size(); ++k)
    if (d[k] >= 0 && d[k] <= cut) {
      m.row.push_back(int(k));
      keep.push_back(Eigen::Index(k));
      ss += d[k] * d[k];
    }
  m.target.resize(Eigen::Index(keep.size()), 3);
  if (N) m.normal.resize(Eigen::Index(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i) {
    m.target.row(Eigen::Index(i)) = Q.row(keep[i]);
    if (N) m.normal.row(Eigen::Index(i)) = N->row(keep[i]);
  }
  m.rms = std::sqrt(ss / double(std::max<std::size_t>(1, keep.size())));
  m.score = m.rms * double(d.size()) / double(std::max<std::size_t>(1, keep.size()));
}

// Where a fit's previous round found each row's closest scan point: the search's radius next
// round (the old point is still on the scan, so the closest one lies no farther than it did
// plus how far the row moved), which lets the BVH prune from the start.
struct ClosestCache {
  Eigen::MatrixXd Y;      // the rows as last queried (empty: no round yet)
  std::vector<double> d;  // their closest distance then (infinity: none within the bound)
};

// Closest scan points (and normals) of the rows of Y, off the scan's border and within `bound`.
Matches match_surface(const ScanView& scan, const Eigen::MatrixXd& Y, double bound, double unit, double factor,
                      ClosestCache* cache = nullptr) {
  std::vector<double> d(std::size_t(Y.rows()), -1);
  Eigen::MatrixXd Q(Y.rows(), 3), N(Y.rows(), 3);
  const bool warm = cache && cache->Y.rows() == Y.rows();
  std::vector<double> found(std::size_t(Y.rows()), std::numeric_limits<double>::infinity());
  tbb::parallel_for(Eigen::Index(0), Y.rows(), [&](Eigen::Index k) {
    double radius = bound;
    if (warm) radius = std::min(bound, cache->d[std::size_t(k)] + (Y.row(k) - cache->Y.row(k)).norm() + 1e-9 * bound);
    const auto sp = scan.surface.closest_point(Y.row(k).transpose(), radius);
    if (sp) found[std::size_t(k)] = sp->distance;
    if (!sp || scan.on_border(*sp)) return;
    d[std::size_t(k)] = sp->distance;
    Q.row(k) = sp->point.transpose();
    N.row(k) = scan.normal.row(sp->face);
  });
  if (cache) {
    cache->Y = Y;
    cache->d = std::move(found);
  }
  Matches m;
  trim(m, d, Q, &N, unit, factor);
  return m;
}

// The same with the nearest scan vertex: coarser, and many times faster, for the coarse search.
Matches match_vertices(const ScanView& scan, const Eigen::MatrixXd& Y, double bound, double unit) {
  std::vector<double> d(std::size_t(Y.rows()), -1);
  Eigen::MatrixXd Q(Y.rows(), 3);
  for (Eigen::Index k = 0; k < Y.rows(); ++k) {
    const auto [i, d2] = scan.coarse_nearest->nearest_within(Y.row(k).transpose(), bound * bound);
    if (i < 0 || scan.border_vertex[std::size_t(scan.coarse[std::size_t(i)])]) continue;
    d[std::size_t(k)] = std::sqrt(d2);
    Q.row(k) = scan.coarse_nearest->points().row(i);
  }
  Matches m;
  trim(m, d, Q, nullptr, unit);
  return m;
}

Eigen::MatrixXd rows_of(const Eigen::MatrixXd& V, const std::vector<int>& ids) {
  Eigen::MatrixXd out(Eigen::Index(ids.size()), 3);
  for (std::size_t i = 0; i < ids.size(); ++i) out.row(Eigen::Index(i)) = V.row(ids[i]);
  return out;
}

// The model on the sampled vertices: x_i(c) = mean_i + B_i c, B stacked 3 rows per vertex.
struct SampledModel {
  std::vector<int> ids;
  Eigen::MatrixXd mean;  // #ids by 3
  Eigen::MatrixXd B;     // 3 #ids by K
  int first_expression = 0;  // columns from here on are expressions
  std::vector<bool> border;  // per row: on the template's outline or mouth
  /// Every `step`-th of these vertices.
  SampledModel every(std::size_t step) const {
    SampledModel out;
    out.first_expression = first_expression;
    std::vector<Eigen::Index> rows;
    for (std::size_t i = 0; i < ids.size(); i += step) {
      rows.push_back(Eigen::Index(i));
      out.ids.push_back(ids[i]);
      out.border.push_back(border[i]);
    }
    out.mean.resize(Eigen::Index(rows.size()), 3);
    out.B.resize(3 * Eigen::Index(rows.size()), B.cols());
    for (std::size_t k = 0; k < rows.size(); ++k) {
      out.mean.row(Eigen::Index(k)) = mean.row(rows[k]);
      out.B.middleRows(3 * Eigen::Index(k), 3) = B.middleRows(3 * rows[k], 3);
    }
    return out;
  }
  Eigen::MatrixXd at(const Eigen::VectorXd& c) const {
    Eigen::MatrixXd X = mean;
    if (B.cols() == 0) return X;
    const Eigen::VectorXd d = B * c;
    for (Eigen::Index i = 0; i < X.rows(); ++i) X.row(i) += d.segment<3>(3 * i).transpose();
    return X;
  }
};

// Indices of `items`, best (lowest key) first.
template <class T, class Key>
std::vector<std::size_t> ranked(const std::vector<T>& items, Key key) {
  std::vector<std::size_t> order(items.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(items[a]) < key(items[b]); });
  return order;
}

struct FitState {
  align::RigidTransform T;
  Eigen::VectorXd c;
  double rms = 1e300, score = 1e300;
  double unit = 1;  // scan units per model unit this state assumes (the units', or the size tried)
};

// Gauss-Newton on pose (rotation, translation, log scale) and coefficients together:
// point-to-plane residuals to the trimmed closest scan points, which let the face slide along
// the scan to where its features fit (point-to-point ICP slides there only slowly), a weak
// point-to-point term on the pose that keeps flat regions from drifting, and the prior N(0, 1)
// on the coefficients against scan noise `sigma_mm`. Every length is in the size st.unit
// assumes: the face is h_model * st.unit tall, matches reach a quarter of that. The first
// `early_iterations` rounds run on `early` (fewer model vertices) and every second scan sample
// of `full_stride`'s; the rest, and the score, on `full`.
struct FitSettings {
  double sigma_mm = 2;     // scan noise against the prior
  double h_model = 100;    // the model's face size (nose bridge to chin, model units)
  double scale_sigma = 0.1;  // the scale's prior (log), around st.unit
  double expression_l1 = 1;  // the Laplace prior on the expression weights (against the N(0, 1) prior's unit)
};
void fit_joint(FitState& st, const ScanView& scan, const SampledModel& full, int iterations, std::size_t full_stride,
               const FitSettings& fs, const SampledModel* early = nullptr, int early_iterations = 0) {
  const double unit = st.unit, sigma = fs.sigma_mm * unit, face_size = fs.h_model * unit, bound = 0.25 * face_size;
  const double scale_sigma = fs.scale_sigma;
  const int K = int(full.B.cols());
  const int P = 7 + K;
  const double w = 1 / (sigma * sigma), w_point = 0.05 * w;
  st.rms = st.score = 1e300;  // until a round has matched
  ClosestCache cache;
  for (int it = 0; it < iterations; ++it) {
    const bool is_early = early && it < early_iterations;
    const SampledModel& sm = is_early ? *early : full;
    const std::size_t scan_stride = is_early ? 2 * full_stride : full_stride;
    const Eigen::MatrixXd X = sm.at(st.c);
    const Eigen::MatrixXd Y = st.T.apply(X);
    // The trim starts wide, so parts far from the scan (an open jaw, raised brows) pull the
    // expression, and narrows to 2.5 medians as the fit settles.
    const double factor = 2.5 + 3.5 * std::max(0.0, 1.0 - double(it) / std::max(1.0, 0.6 * iterations));
    const Matches m = match_surface(scan, Y, bound, unit, factor, &cache);
    if (m.row.size() < 50) break;
    // Rows: each matched model vertex against its scan point, then scan points against the
    // nearest model vertex (what pulls an open jaw or raised brows towards parts of the scan
    // that no model vertex is near), point-to-plane with the scan's normal.
    std::vector<int> rows(m.row);
    std::vector<Eigen::Vector3d> target, normal;
    for (std::size_t i = 0; i < m.row.size(); ++i) {
      target.push_back(m.target.row(Eigen::Index(i)).transpose());
      normal.push_back(m.normal.row(Eigen::Index(i)).transpose());
    }
    const std::size_t n_forward = rows.size();
    if (!scan.sample.empty()) {
      const geometry::NearestPoints near_model(Y);
      std::vector<double> d(scan.sample.size(), -1);
      std::vector<int> to(scan.sample.size(), -1);
      tbb::parallel_for(std::size_t(0), scan.sample.size(), [&](std::size_t j) {
        if (j % scan_stride) return;
        const auto [k, d2] = near_model.nearest_within(scan.V().row(scan.sample[j]).transpose(), bound * bound);
        if (k < 0 || sm.border[std::size_t(k)]) return;
        d[j] = std::sqrt(d2);
        to[j] = int(k);
      });
      const double cut = trim_cut(d, factor, unit).first;
      // Only the piece of the scan the face is on pulls: a neck or shoulders the scanner saw
      // apart from the face (a laser shadow under the jaw), ears and hair fragments would drag
      // the chin or the outline onto themselves (ict-s003's neutral: the upright fit put the chin
      // on the neck, the face 14 % too large, and lost to an upside-down one, 120 mm off; with
      // this the upright one wins, and with the face piece's own axes among the starts it is
      // 1.2 mm off: largest_piece). The face's piece: where most of the scan points near the
      // model lie.
      std::unordered_map<int, int> votes;
      for (std::size_t j = 0; j < d.size(); ++j)
        if (d[j] >= 0 && d[j] <= cut) ++votes[scan.piece[std::size_t(scan.sample[j])]];
      int face_piece = -1, most = 0;
      for (const auto& [piece, count] : votes)
        if (count > most) most = count, face_piece = piece;
      for (std::size_t j = 0; j < d.size(); ++j)
        if (d[j] >= 0 && d[j] <= cut && scan.piece[std::size_t(scan.sample[j])] == face_piece) {
          rows.push_back(to[j]);
          target.push_back(scan.V().row(scan.sample[j]).transpose());
          normal.push_back(scan.sample_normal.row(Eigen::Index(j)).transpose());
        }
    }
    const Eigen::Index n = Eigen::Index(rows.size());
    Eigen::MatrixXd J(n, P);
    Eigen::VectorXd e(n);
    Eigen::Matrix<double, 7, 7> Hp = Eigen::Matrix<double, 7, 7>::Zero();
    Eigen::Matrix<double, 7, 1> gp = Eigen::Matrix<double, 7, 1>::Zero();
    const Eigen::Matrix3d sRt = st.T.scale * st.T.R.transpose();
    tbb::parallel_for(Eigen::Index(0), n, [&](Eigen::Index i) {
      const int k = rows[std::size_t(i)];
      const Eigen::Vector3d y = Y.row(k).transpose(), nn = normal[std::size_t(i)];
      const Eigen::Vector3d z = y - st.T.t;
      J.block<1, 3>(i, 0) = z.cross(nn).transpose();
      J.block<1, 3>(i, 3) = nn.transpose();
      J(i, 6) = nn.dot(z);
      if (K) {
        const Eigen::Vector3d v = sRt * nn;
        J.block(i, 7, 1, K) = v[0] * sm.B.row(3 * k) + v[1] * sm.B.row(3 * k + 1) + v[2] * sm.B.row(3 * k + 2);
      }
      e[i] = nn.dot(y - target[std::size_t(i)]);
    });
    for (std::size_t i = 0; i < n_forward; ++i) {
      const Eigen::Vector3d y = Y.row(rows[i]).transpose(), z = y - st.T.t;
      Eigen::Matrix<double, 3, 7> Jp;
      Jp.block<3, 3>(0, 0) << 0, z[2], -z[1], -z[2], 0, z[0], z[1], -z[0], 0;  // d(w x z)/dw = -[z]x
      Jp.block<3, 3>(0, 3).setIdentity();
      Jp.col(6) = z;
      Hp.noalias() += Jp.transpose() * Jp;
      gp.noalias() += Jp.transpose() * (y - target[i]);
    }
    // The gradient of every unknown first: data, the pose's point-to-point term, the priors.
    Eigen::VectorXd g = w * (J.transpose() * e);
    g.head<7>() += w_point * gp;
    for (int j = 0; j < K; ++j) g[7 + j] += st.c[j];
    // A face makes few expressions at once: a Laplace prior on the (non-negative) expression
    // weights, fs.expression_l1 * sum c_j, keeps the fit from explaining a surprise by eye
    // gaze, a rolled lip and a stretched mouth together (sim-dev ict-s002 surprise: eyeLookOut_L
    // 1.31, mouthRollLower 1.30 where the truth has jawOpen 0.49). Measured in landmarks-detect.md.
    for (int j = sm.first_expression; j < K; ++j) g[7 + j] += fs.expression_l1;
    // The scan's units say how big a face is: the size of the mean face within a prior of
    // 10 % (the modes carry a person's own size; 30 % around a size searched for), so a bad
    // start cannot shrink the face into a patch of the scan.
    const double log_scale = std::log(st.T.scale / unit), w_scale = 1 / (scale_sigma * scale_sigma);
    g[6] += w_scale * log_scale;
    // Expression weights are blendshape weights, between none and the full expression. A weight
    // at a bound that its gradient pushes past stays there, out of the step (most of a model's
    // expressions, most rounds: J^T J, the largest cost of a step, is then formed over the
    // others alone); a weight that the step, solved without them, would still push past its
    // bound is held too, and the step solved again (an active set).
    std::vector<int> cols;  // the unknowns the step solves for
    for (int p = 0; p < P; ++p) {
      const int j = p - 7;
      const bool pushed_out = j >= sm.first_expression && ((st.c[j] <= 0 && g[p] > 0) || (st.c[j] >= kMaxExpressionWeight && g[p] < 0));
      if (!pushed_out) cols.push_back(p);
    }
    const Eigen::Index m_cols = Eigen::Index(cols.size());
    Eigen::MatrixXd Js(n, m_cols);
    for (Eigen::Index q = 0; q < m_cols; ++q) Js.col(q) = J.col(cols[std::size_t(q)]);
    // J^T J in two halves at once.
    const Eigen::Index half = n / 2;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m_cols, m_cols), H2 = Eigen::MatrixXd::Zero(m_cols, m_cols);
    tbb::parallel_invoke([&] { H.selfadjointView<Eigen::Lower>().rankUpdate(Js.topRows(half).transpose(), w); },
                         [&] { H2.selfadjointView<Eigen::Lower>().rankUpdate(Js.bottomRows(n - half).transpose(), w); });
    H += H2;
    H = H.selfadjointView<Eigen::Lower>();
    H.topLeftCorner<7, 7>() += w_point * Hp;  // the pose's unknowns are always the first seven
    for (Eigen::Index q = 7; q < m_cols; ++q) H(q, q) += 1;
    H(6, 6) += w_scale;
    H.diagonal() *= 1.0 + 1e-6;
    Eigen::VectorXd gs(m_cols);
    for (Eigen::Index q = 0; q < m_cols; ++q) gs[q] = g[cols[std::size_t(q)]];
    std::vector<bool> held(std::size_t(m_cols), false);
    Eigen::VectorXd dxs;
    for (int round = 0; round < 4; ++round) {
      Eigen::MatrixXd Hh = H;
      Eigen::VectorXd gh = gs;
      for (Eigen::Index q = 0; q < m_cols; ++q)
        if (held[std::size_t(q)]) {
          Hh.row(q).setZero();
          Hh.col(q).setZero();
          Hh(q, q) = 1;
          gh[q] = 0;
        }
      dxs = -Hh.ldlt().solve(gh);
      bool more = false;
      for (Eigen::Index q = 0; q < m_cols; ++q) {
        const int j = cols[std::size_t(q)] - 7;
        if (j < sm.first_expression) continue;
        const double next = st.c[j] + dxs[q];
        const bool at_bound = (st.c[j] <= 0 && next < 0) || (st.c[j] >= kMaxExpressionWeight && next > kMaxExpressionWeight);
        if (!held[std::size_t(q)] && at_bound) held[std::size_t(q)] = more = true;
      }
      if (!more) break;
    }
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(P);
    for (Eigen::Index q = 0; q < m_cols; ++q) dx[cols[std::size_t(q)]] = dxs[q];
    if (!dx.allFinite()) break;
    // A step that moves the pose by much is a linearisation far from valid: shortened.
    const double reach = std::max({dx.head<3>().norm() / 0.1, dx.segment<3>(3).norm() / (0.05 * face_size), std::abs(dx[6]) / 0.05, 1.0});
    dx /= reach;
    const Eigen::Vector3d omega = dx.head<3>();
    if (omega.norm() > 0) st.T.R = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix() * st.T.R;
    st.T.t += dx.segment<3>(3);
    st.T.scale *= std::exp(dx[6]);
    if (K) st.c += dx.tail(K);
    for (int j = sm.first_expression; j < K; ++j) st.c[j] = std::clamp(st.c[j], 0.0, kMaxExpressionWeight);
    if (dx.head<7>().norm() < 1e-6 && (K == 0 || dx.tail(K).norm() < 1e-4)) break;
  }
  // The fit's score: the state it ends in, at the final trim, comparable between fits.
  const Matches m = match_surface(scan, st.T.apply(full.at(st.c)), bound, unit, 2.5, &cache);
  if (m.row.size() >= 50) st.rms = m.rms, st.score = m.score;
}

// The model's reference points: its frame, nose tip and face size (iBUG 28 to 9), on the mean.
struct ModelReference {
  IbugLayout layout;  // completed: every iBUG point
  FaceFrame frame;
  Eigen::Vector3d nose_tip;
  double h = 100;  // model units
};
ModelReference model_reference(const FaceModel& model) {
  ModelReference m;
  const Mesh& mean = model.mean;
  m.layout = completed(model.ibug68);
  m.frame = face_frame(mean.V, mean.F, m.layout);
  using landmarks::ibug::ibug_index;
  m.nose_tip = m.layout[ibug_index(landmarks::ibug::kNoseTip)]->on(mean.V, mean.F).transpose();
  m.h = (m.layout[ibug_index(landmarks::ibug::kNoseBridge)]->on(mean.V, mean.F) -
         m.layout[ibug_index(landmarks::ibug::kChin)]->on(mean.V, mean.F)).norm();
  return m;
}

// The scan's principal axes: the face is tallest along the first and flattest along the third
// (of the vertices `keep` marks: those in a face, or those of one piece).
struct ScanAxes {
  Eigen::MatrixXd P_used;  // the vertices kept
  Eigen::RowVector3d centre;
  Eigen::Vector3d tall, wide, flat;
  double spread = 0;  // the covariance's trace
};
ScanAxes scan_axes(const Mesh& scan, const std::vector<bool>& keep) {
  ScanAxes s;
  s.P_used.resize(std::count(keep.begin(), keep.end(), true), 3);
  for (Eigen::Index v = 0, i = 0; v < scan.V.rows(); ++v)
    if (keep[std::size_t(v)]) s.P_used.row(i++) = scan.V.row(v);
  s.centre = s.P_used.colwise().mean();
  const Eigen::MatrixXd C = s.P_used.rowwise() - s.centre;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C.transpose() * C / double(C.rows()));
  s.tall = eig.eigenvectors().col(2), s.wide = eig.eigenvectors().col(1), s.flat = eig.eigenvectors().col(0);
  s.spread = eig.eigenvalues().sum();
  return s;
}

// The vertices of the scan's largest connected piece (by vertex count). A scan that also holds
// the shoulders, apart from the face below a laser shadow under the jaw, has its axes turned by
// them: on sim-dev ict-s003 the tall axis of the whole scan is 22-25 degrees off the face's on
// every capture, that of the largest piece (face and scalp) within 4. From the whole scan's
// axes alone the neutral's coarse search ended 12-40 degrees off and its fit 19 mm off.
std::vector<bool> largest_piece(const ScanView& view) {
  std::unordered_map<int, int> size;
  for (std::size_t v = 0; v < view.piece.size(); ++v)
    if (view.in_face[v]) ++size[view.piece[v]];
  int best = -1, most = 0;
  for (const auto& [piece, n] : size)
    if (n > most) most = n, best = piece;
  std::vector<bool> keep(view.piece.size(), false);
  for (std::size_t v = 0; v < keep.size(); ++v) keep[v] = view.in_face[v] && view.piece[v] == best;
  return keep;
}

// Whether two sets of axes are the same to within `degrees` (the tall and the flat axis each,
// either way round).
bool same_axes(const ScanAxes& a, const ScanAxes& b, double degrees) {
  const double c = std::cos(degrees * std::numbers::pi / 180);
  return std::abs(a.tall.dot(b.tall)) > c && std::abs(a.flat.dot(b.flat)) > c;
}

// Units unknown: a first guess from the spread of the scan against the mean face's, which
// the coarse search refines (a scan may hold a whole head and shoulders).
double unit_from_spread(const ScanAxes& axes, const Mesh& mean, const std::string& source) {
  const Eigen::MatrixXd Cm = mean.V.rowwise() - mean.V.colwise().mean();
  const double unit = std::sqrt(axes.spread / ((Cm.transpose() * Cm).trace() / double(Cm.rows())));
  if (!(unit > 0) || !std::isfinite(unit)) throw Error(source + ": the scan has no extent: its size cannot be estimated");
  return unit;
}

// The model on every `step`-th template vertex (the shape modes, then the expressions), so a
// fit round costs a fraction of the whole face.
SampledModel sample_model(const Mesh& mean, const std::vector<const Eigen::MatrixXd*>& modes, int K_id, int step) {
  const int K = int(modes.size());
  SampledModel sm;
  for (int v = 0; v < mean.V.rows(); v += std::max(1, step)) sm.ids.push_back(v);
  sm.mean = rows_of(mean.V, sm.ids);
  sm.first_expression = K_id;
  const std::vector<bool> template_border = find_borders(mean.F, mean.V.rows()).vertex;
  for (int v : sm.ids) sm.border.push_back(template_border[std::size_t(v)]);
  sm.B.resize(3 * Eigen::Index(sm.ids.size()), K);
  for (int j = 0; j < K; ++j)
    for (std::size_t i = 0; i < sm.ids.size(); ++i) sm.B.block<3, 1>(3 * Eigen::Index(i), j) = modes[std::size_t(j)]->row(sm.ids[i]).transpose();
  return sm;
}

// Coarse starts: "out of the face" is either way along the flattest axis, "up" either way
// along the tallest (or the widest, for scans wider than tall). Each start puts the model's
// nose tip on the scan point farthest out near the middle (or above or below it), at the
// size the units give (or each size tried).
std::vector<FitState> coarse_starts(const ScanAxes& ax, const ModelReference& ref, double unit, bool estimate_scale, int K) {
  auto farthest_out = [&](const Eigen::Vector3d& n) {
    double best = -1e300;
    Eigen::Vector3d tip = ax.centre.transpose();
    for (Eigen::Index i = 0; i < ax.P_used.rows(); ++i) {
      const Eigen::Vector3d p = ax.P_used.row(i).transpose() - ax.centre.transpose();
      const double along = p.dot(n);
      if ((p - along * n).norm() < 0.5 * ref.h * unit && along > best) best = along, tip = ax.P_used.row(i).transpose();
    }
    return tip;
  };
  const Eigen::Vector3d tips[2] = {farthest_out(ax.flat), farthest_out(-ax.flat)};
  std::vector<FitState> starts;
  for (int up_axis = 0; up_axis < 2; ++up_axis)
    for (int su : {1, -1})
      for (int sn : {1, -1}) {
        const Eigen::Vector3d n = sn * ax.flat, u = su * (up_axis == 0 ? ax.tall : ax.wide);
        Eigen::Matrix3d S;
        S.col(0) = u.cross(n);
        S.col(1) = u;
        S.col(2) = n;
        align::RigidTransform T;
        T.R = S * ref.frame.axes.transpose();
        const Eigen::Vector3d& tip = tips[sn > 0 ? 0 : 1];
        // The farthest-out point may be the chin or hair: also start 0.15 h and 0.3 h above
        // and below it. Without units, at seven sizes as well.
        for (double size : estimate_scale ? std::vector<double>{1.25, 1.0, 0.8, 0.64, 0.5, 0.4, 0.32} : std::vector<double>{1.0}) {
          T.scale = size * unit;
          for (double shift : {0.0, 0.15, -0.15, 0.3, -0.3}) {
            T.t = tip + shift * ref.h * T.scale * u - T.scale * (T.R * ref.nose_tip);
            starts.push_back({T, Eigen::VectorXd::Zero(K)});
          }
        }
      }
  return starts;
}

// A few rounds of rigid ICP on the mean face against the scan's vertices for every start, then
// more for the best dozen (independent: in parallel). The size stays: the units, or the size
// tried (ICP with a free scale shrinks the face). Returns the starts ranked, best first.
// The first rounds, which only rank the starts, use `rank_V` (fewer points); the best dozen go on
// with `coarse_V`.
std::vector<std::size_t> coarse_search(std::vector<FitState>& starts, const ScanView& view, const Eigen::MatrixXd& rank_V,
                                       const Eigen::MatrixXd& coarse_V, double h_model, double unit) {
  auto rigid_icp = [&](FitState& st, int rounds, const Eigen::MatrixXd& pts) {
    for (int it = 0; it < rounds; ++it) {
      const double s_now = st.T.scale;
      const Matches m = match_vertices(view, st.T.apply(pts), 0.25 * h_model * s_now, s_now);
      if (m.row.size() < 50) {
        st.score = 1e300;
        return;
      }
      st.score = m.score / s_now * unit;  // in the units' terms, comparable across sizes
      st.T = align::weighted_procrustes(s_now * rows_of(pts, m.row), m.target, {}, false);
      st.T.scale = s_now;
    }
  };
  tbb::parallel_for(std::size_t(0), starts.size(), [&](std::size_t i) { rigid_icp(starts[i], 4, rank_V); });
  auto score_of = [](const FitState& st) { return st.score; };
  {
    std::vector<std::size_t> rank = ranked(starts, score_of);
    rank.resize(std::min<std::size_t>(rank.size(), 12));
    tbb::parallel_for(std::size_t(0), rank.size(), [&](std::size_t i) { rigid_icp(starts[rank[i]], 6, coarse_V); });
  }
  return ranked(starts, score_of);
}

constexpr std::array<double, 5> kShift{0.0, 0.06, -0.06, 0.12, -0.12};  // up the face, x h
constexpr std::size_t kShifts = kShift.size();

// The best distinct starts (apart in place, turn or size), each also moved a little up and
// down the face (the mean face may sit too high or low on a face of other proportions): the
// candidates for a short joint fit.
std::vector<FitState> distinct_candidates(const std::vector<FitState>& starts, const std::vector<std::size_t>& order,
                                          const ModelReference& ref, int wanted) {
  std::vector<FitState> candidates;
  for (std::size_t i : order) {
    if (starts[i].score > 1e299 || candidates.size() >= kShifts * std::size_t(std::max(1, wanted))) break;
    bool distinct = true;
    for (const auto& c : candidates)
      distinct = distinct && ((c.T.t - starts[i].T.t).norm() > 0.05 * ref.h * c.unit || (c.T.R.transpose() * starts[i].T.R).trace() < 2.9 ||
                              std::abs(std::log(c.unit / starts[i].unit)) > 0.1);
    if (!distinct) continue;
    const Eigen::Vector3d up = starts[i].T.R * ref.frame.axes.col(1);
    for (double shift : kShift) {
      FitState c = starts[i];
      c.T.t += shift * ref.h * c.unit * up;
      candidates.push_back(c);
    }
  }
  return candidates;
}

// The expression that opens the jaw: the one that moves the chin (iBUG 9) the farthest down the
// face, if any moves it by a twentieth of the face (h) at least (ICT's jawOpen, the Surrey model's
// surprise). Its column among the fit's unknowns (K_id + j), or -1.
int jaw_expression(const FaceModel& model, const ModelReference& ref, int K_id) {
  using landmarks::ibug::ibug_index;
  const auto& chin = ref.layout[ibug_index(landmarks::ibug::kChin)];
  int best = -1;
  double lowest = -0.05 * ref.h;
  for (std::size_t j = 0; j < model.expressions.size(); ++j) {
    const double down = chin->on(model.expressions[j].D, model.mean.F).dot(ref.frame.axes.col(1));
    if (down < lowest) lowest = down, best = K_id + int(j);
  }
  return best;
}

// A mouth open wide is a minimum the fit cannot climb out of from a closed one: the closed lips
// bridge the scan's mouth hole at no cost (a model vertex over a hole matches nothing) and the
// shape modes stretch the chin down to the scan's (sim-dev ict-s002 surprise: the model's lower
// lip on the scan's upper lip, 30 mm off). So the best candidates after their short fits are
// each tried again from their start with the jaw open at `weight`: a twin, given the same short
// fit, that competes with the rest for the final fits. None when `jaw` is -1.
std::vector<FitState> open_jaw_twins(const std::vector<FitState>& candidates, const std::vector<std::size_t>& rank,
                                     std::size_t count, int jaw, double weight) {
  std::vector<FitState> twins;
  if (jaw < 0) return twins;
  for (std::size_t i = 0; i < std::min(count, rank.size()); ++i) {
    twins.push_back(candidates[rank[i]]);
    twins.back().c[jaw] = weight;
  }
  return twins;
}

// Each candidate's fit works in the size it assumes; scores compare in model units.
double model_score(const FitState& st) { return st.score / st.unit; }

// How much the scan's shape pins a point down: 1 - |mean of the unit normals of the scan
// vertices within `radius`| (0 on flat skin, where a point can slide unseen; larger at the nose,
// the eye corners, the lips). On sim-dev's sure fits it ranks the wrong points (over 3 mm) below
// the right ones with probability 0.84, where the fit's local misfit ranked them so with 0.37.
double shape_spread(const ScanView& view, const Eigen::Vector3d& p, double radius) {
  const std::vector<Eigen::Index> near = view.nearest->k_nearest(p, 120);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (Eigen::Index i : near) {
    if ((view.nearest->points().row(i).transpose() - p).norm() > radius) continue;
    sum += view.used_normal.row(i).transpose();
    ++n;
  }
  return n < 5 ? 0.0 : 1 - sum.norm() / n;
}

// The points of the fitted model on the scan: template vertices 0..47 moved by the model's
// local misfit (the mean offset to the scan of the fitted vertices within 0.05 h: a non-rigid
// touch the modes cannot give) and snapped to the scan, with a confidence each (how much of the
// scan lies around the point, times how firmly the scan's shape there pins it: shape_spread
// within 0.06 h, full at 0.1); the model's iBUG-68 points snapped the same way.
void place_points(DetectResult& r, const geometry::MeshQuery& surface, const ScanView& view, const Mesh& mean,
                  const ModelReference& ref, const Eigen::MatrixXd& identity) {
  const align::RigidTransform& T = r.pose;
  const double h_model = ref.h;
  const double h = h_model * T.scale;  // the face size on the scan
  // Snapped as the truth is defined (the closest scan point), but a point the scan does not
  // reach must not snap through the head to its far side: the closest among points not
  // behind it (probed from p moved out of the face).
  const Eigen::Vector3d out_dir = T.R * ref.frame.axes.col(2);
  r.face_axes = T.R * ref.frame.axes;
  r.face_size = h;
  // A point that edges a hole (an eyelid over the eye socket, a lip over the mouth) snaps to
  // its own side of it: `side` (unit; zero for others) says which way that is, and the point
  // is probed from there too.
  auto snap = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& side = Eigen::Vector3d::Zero()) {
    Eigen::Vector3d snapped = p;
    double best_d = 1e300;
    for (double delta : {0.0, 0.05, 0.1, 0.2})
      for (double along : {0.0, 0.02, 0.04, 0.06}) {
        if (along > 0 && side.isZero()) break;
        const auto sp = surface.closest_point(p + delta * h * out_dir + along * h * side);
        if (!sp) continue;
        const double d = (sp->point - p).norm();
        if ((sp->point - p).dot(out_dir) > -0.02 * h && (sp->point - p).dot(side) > -0.01 * h && d < best_d)
          best_d = d, snapped = sp->point;
      }
    if (best_d > 1e299)
      if (const auto sp = surface.closest_point(p)) snapped = sp->point;
    return snapped;
  };
  const Eigen::Vector3d up_dir = T.R * ref.frame.axes.col(1);
  auto side_of = [&](int k) -> Eigen::Vector3d {
    const std::string_view n = landmarks::names()[std::size_t(k)];
    if (n.starts_with("eye_upper") || n.starts_with("lip_upper_inner")) return up_dir;
    if (n.starts_with("eye_lower") || n.starts_with("lip_lower_inner")) return -up_dir;
    return Eigen::Vector3d::Zero();
  };
  // The iBUG-68 points of the fitted model, snapped the same way (NaN where the model has none).
  r.ibug68 = Eigen::MatrixXd::Constant(landmarks::ibug::kCount, 3, std::numeric_limits<double>::quiet_NaN());
  for (int i = 0; i < landmarks::ibug::kCount; ++i)
    if (ref.layout[std::size_t(i)])
      r.ibug68.row(i) = snap(ref.layout[std::size_t(i)]->on(r.fitted.V, r.fitted.F).transpose()).transpose();
  // Where each point lies on the fitted face. An iBUG point is the model's own vertex, the same
  // skin on every face; a constructed point (temples, forehead, eyelids, cheeks, mentolabial:
  // landmarks-48.md's frontal rays from guides among the iBUG points) moves with the face's
  // proportions, and template vertex k is where the rule fell on the model's mean only. So the
  // rule is applied to the fitted identity (its expression left out: the point stays on the
  // neutral's skin as the face moves, as the convention asks) and the point read off the fitted
  // face at the same place. Where the ray misses the model (its forehead and temples end inside
  // the guides: ICT's on a tall forehead), it is cast onto the scan, which goes on beyond the
  // model's edge, and moved by the model's expression at the template vertex. Measured on the
  // sim-dev scans with the model that made the person (docs/landmarks-detect.md): 1.33 -> 1.07
  // mm mean over 28 scans against the template vertices alone; sfm-s001 1.39-2.24 -> 0.74-1.76,
  // ict-s003's worst points 6.6-9.4 -> 2.2-3.4 mm.
  std::array<std::optional<TemplatePoint>, landmarks::kCount> built;
  std::array<std::optional<Eigen::Vector3d>, landmarks::kCount> on_scan;
  {
    const geometry::MeshQuery id_query(identity, r.fitted.F);
    landmarks::Ibug68 ib;
    for (int i = 0; i < landmarks::ibug::kCount; ++i)
      if (ref.layout[std::size_t(i)]) ib.points[std::size_t(i)] = ref.layout[std::size_t(i)]->on(identity, r.fitted.F).transpose();
    const landmarks::Conversion conv = landmarks::landmarks_from_ibug68(ib, id_query, "the fitted face");
    for (int k = 0; k < landmarks::kCount; ++k) {
      if (conv.how[std::size_t(k)] == landmarks::Construction::ray) {
        if (const auto at = id_query.closest_point(conv.landmarks.P.row(k).transpose())) {
          built[std::size_t(k)] = TemplatePoint{at->face, at->bary};
          r.found[std::size_t(k)] = DetectResult::Found::rule_on_fitted_face;
        }
      } else if (conv.how[std::size_t(k)] == landmarks::Construction::closest) {
        const Eigen::Vector3d G = conv.guide.P.row(k).transpose();
        if (const auto hit = surface.first_hit(G + 2 * conv.h * conv.out, -conv.out, 0, 4 * conv.h))
          on_scan[std::size_t(k)] = hit->point + (r.fitted.V.row(k) - identity.row(k)).transpose(),
          r.found[std::size_t(k)] = DetectResult::Found::rule_on_scan;
      }
    }
  }
  for (int k = 0; k < landmarks::kCount; ++k) {
    double ss = 0;
    int n = 0, missing = 0;
    // The point on the fitted face, and its nearest vertex (the centre of its neighbourhood).
    Eigen::Vector3d on_fit = r.fitted.V.row(k).transpose();
    int centre = k;
    if (const auto& b = built[std::size_t(k)]) {
      on_fit = b->on(r.fitted.V, r.fitted.F).transpose();
      Eigen::Index c = 0;
      b->bary.maxCoeff(&c);
      centre = r.fitted.F(b->face, int(c));
    }
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    int n_off = 0;
    for (Eigen::Index v = 0; v < mean.V.rows(); ++v) {
      const double dist = (mean.V.row(v) - mean.V.row(centre)).norm();
      if (dist > 0.08 * h_model) continue;
      const auto q = surface.closest_point(r.fitted.V.row(v).transpose(), 0.05 * h);
      if (!q) {
        ++missing;
        continue;
      }
      ss += q->distance * q->distance;
      ++n;
      if (dist <= 0.05 * h_model) {
        offset += q->point - r.fitted.V.row(v).transpose();
        ++n_off;
      }
    }
    const Eigen::Vector3d p = on_scan[std::size_t(k)] ? *on_scan[std::size_t(k)]
                              : Eigen::Vector3d(on_fit + (n_off ? Eigen::Vector3d(offset / n_off) : Eigen::Vector3d::Zero()));
    const Eigen::Vector3d snapped = snap(p, side_of(k));
    r.landmarks.P.row(k) = snapped.transpose();
    const double rms = n ? std::sqrt(ss / n) : 0.05 * h;
    r.local_rms[std::size_t(k)] = rms;
    const double covered = double(n) / double(std::max(1, n + missing));
    r.confidence[std::size_t(k)] = covered * std::min(1.0, shape_spread(view, snapped, 0.06 * h) / 0.1);
  }
}

}  // namespace

const char* found_name(DetectResult::Found found) {
  switch (found) {
    case DetectResult::Found::rule_on_fitted_face: return "rule on the fitted face";
    case DetectResult::Found::rule_on_scan: return "rule on the scan";
    default: return "model vertex";
  }
}

// The phases, each a function above: the scan's edges and normals (ScanView), its principal
// axes, the sampled model, the coarse starts and their rigid search, the distinct candidates'
// short joint fits, the finalists' full fits, and the points placed on the scan.
DetectResult detect_landmarks(const Mesh& scan, const geometry::MeshQuery& surface, const FaceModel& model,
                              const DetectOptions& o, const std::string& source) {
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [t0] { return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(); };
  DetectResult r;
  // The shape modes, then the model's expressions (if any) as further modes: a scan may smile.
  const int K_id = o.max_modes < 0 ? int(model.modes.size()) : std::min<int>(o.max_modes, int(model.modes.size()));
  std::vector<const Eigen::MatrixXd*> modes;
  for (int j = 0; j < K_id; ++j) modes.push_back(&model.modes[std::size_t(j)].D);
  for (const auto& e : model.expressions) modes.push_back(&e.D);
  const int K = int(modes.size());
  double unit = (model.mean.units.empty() ? 1e-3 : metres_per_unit(model.mean.units)) /
                (scan.units.empty() ? 1e-3 : metres_per_unit(scan.units));  // model units -> scan units
  const Mesh& mean = model.mean;
  const ScanView view(surface);
  r.scan_roughness = view.roughness;
  r.ms_phase[0] = since();
  const ModelReference ref = model_reference(model);
  const ScanAxes axes = scan_axes(scan, view.in_face);
  if (o.estimate_scale) unit = unit_from_spread(axes, mean, source);
  else r.units_scale = unit;
  const SampledModel sm = sample_model(mean, modes, K_id, o.sample_step);
  // The coarse search needs far fewer points, and its first rounds fewer still; the candidates'
  // short fits only choose which go to the end: fewer points on both sides.
  const SampledModel coarse_sm = sm.every(4);
  const Eigen::MatrixXd rank_V = sm.every(4 * std::size_t(std::max(1, o.coarse_thin))).mean;
  const std::size_t short_step = std::size_t(std::max(1, o.candidate_step));
  const SampledModel short_sm = sm.every(short_step);

  std::vector<FitState> starts = coarse_starts(axes, ref, unit, o.estimate_scale, K);
  // The face's own piece may be turned from the whole scan (shoulders): its axes start too,
  // when it holds a fifth of the scan at least (a scan in many small pieces has no such piece).
  if (const ScanAxes piece_axes = scan_axes(scan, largest_piece(view));
      5 * piece_axes.P_used.rows() >= axes.P_used.rows() && !same_axes(axes, piece_axes, 10)) {
    const std::vector<FitState> more = coarse_starts(piece_axes, ref, unit, o.estimate_scale, K);
    starts.insert(starts.end(), more.begin(), more.end());
  }
  const std::vector<std::size_t> order = coarse_search(starts, view, rank_V, coarse_sm.mean, ref.h, unit);
  r.ms_phase[1] = since();
  if (starts[order[0]].score > 1e299) throw Error(source + ": no pose of the face model fits the scan (is it a face, and in known units?)");
  for (auto& st : starts) st.unit = st.T.scale;  // each start's size (the units', unless searched for)

  std::vector<FitState> candidates = distinct_candidates(starts, order, ref, o.candidates);
  const double scale_sigma = o.estimate_scale ? 0.3 : 0.1;  // a size searched for on a grid is known more loosely
  const FitSettings settings{o.sigma_mm, ref.h, scale_sigma, o.expression_l1};
  const std::vector<FitState> unfitted = candidates;
  auto short_fits = [&](std::size_t from) {  // candidates from..end, in parallel
    tbb::parallel_for(from, candidates.size(), [&](std::size_t i) {
      fit_joint(candidates[i], view, short_sm, o.candidate_iterations, short_step, settings);
    });
  };
  short_fits(0);
  // The best few are fitted to the end (in parallel), and the closest fit wins.
  std::vector<std::size_t> rank = ranked(candidates, model_score);
  const std::size_t n_finalists = std::size_t(std::max(1, o.finalists));
  const int jaw = o.open_jaw > 0 ? jaw_expression(model, ref, K_id) : -1;
  if (jaw >= 0) r.jaw_expression = model.expressions[std::size_t(jaw - K_id)].name;
  const std::vector<FitState> twins = open_jaw_twins(unfitted, rank, n_finalists, jaw, o.open_jaw);
  const std::size_t first = candidates.size();  // the twins' indices start here
  if (!twins.empty()) {
    candidates.insert(candidates.end(), twins.begin(), twins.end());
    short_fits(first);
    rank = ranked(candidates, model_score);
  }
  rank.resize(std::min(rank.size(), n_finalists));
  r.ms_phase[2] = since();
  const SampledModel half_sm = sm.every(2);
  std::vector<FitState> finals(rank.size());
  tbb::parallel_for(std::size_t(0), rank.size(), [&](std::size_t i) {
    finals[i] = candidates[rank[i]];
    fit_joint(finals[i], view, sm, o.iterations, 2, settings, &half_sm, o.half_iterations);
  });
  const auto best = std::min_element(finals.begin(), finals.end(),
                                     [&](const FitState& a, const FitState& b) { return model_score(a) < model_score(b); });
  r.start = int(rank[std::size_t(best - finals.begin())]);
  r.started_open = std::size_t(r.start) >= first;
  const FitState& st = *best;
  r.ms_phase[3] = since();
  r.fit_rms = st.rms;
  Eigen::MatrixXd X_id = mean.V;  // the fitted identity, its expression left out (for the constructed points)
  for (int j = 0; j < K_id; ++j) X_id += st.c[j] * *modes[std::size_t(j)];
  Eigen::MatrixXd X = X_id;
  for (int j = K_id; j < K; ++j) X += st.c[j] * *modes[std::size_t(j)];
  r.pose = st.T;
  r.coefficients = st.c;
  r.fitted.V = st.T.apply(X);
  r.fitted.F = mean.F;
  r.fitted.units = scan.units;
  place_points(r, surface, view, mean, ref, st.T.apply(X_id));
  r.ms = since();
  return r;
}

}  // namespace facerig::reconstruct
