#include "reconstruct/detect.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "reconstruct/fit.h"

namespace facerig::reconstruct {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct Matches {
  std::vector<int> vertex;     // template vertex
  Eigen::MatrixXd target;      // closest scan point per match
  double rms = 1e300;          // of the kept matches
  double score = 1e300;        // rms charged for what was dropped (few matches fit anything)
};

// Closest scan points of the posed model vertices `ids` (Y: their positions, row k for
// ids[k]), trimmed: farther than max(2.5 median, 1 mm) (in scan units, scaled by `unit`) or
// than `bound` are dropped.
Matches match(const geometry::MeshQuery& surface, const Eigen::MatrixXd& Y, const std::vector<int>& ids, double bound,
              double unit) {
  std::vector<double> d(ids.size(), -1);
  Eigen::MatrixXd Q(Eigen::Index(ids.size()), 3);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto sp = surface.closest_point(Y.row(Eigen::Index(k)).transpose(), bound);
    if (!sp) continue;
    d[k] = sp->distance;
    Q.row(Eigen::Index(k)) = sp->point.transpose();
  }
  std::vector<double> found;
  for (double x : d)
    if (x >= 0) found.push_back(x);
  Matches m;
  if (found.size() < 50) return m;
  const double cut = std::max(2.5 * median(found), 1.0 * unit);
  std::vector<Eigen::Index> keep;
  double ss = 0;
  for (std::size_t k = 0; k < ids.size(); ++k)
    if (d[k] >= 0 && d[k] <= cut) {
      m.vertex.push_back(ids[k]);
      keep.push_back(Eigen::Index(k));
      ss += d[k] * d[k];
    }
  m.target.resize(Eigen::Index(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i) m.target.row(Eigen::Index(i)) = Q.row(keep[i]);
  m.rms = std::sqrt(ss / double(std::max<std::size_t>(1, keep.size())));
  m.score = m.rms * double(ids.size()) / double(std::max<std::size_t>(1, keep.size()));
  return m;
}

Eigen::MatrixXd rows_of(const Eigen::MatrixXd& V, const std::vector<int>& ids) {
  Eigen::MatrixXd out(Eigen::Index(ids.size()), 3);
  for (std::size_t i = 0; i < ids.size(); ++i) out.row(Eigen::Index(i)) = V.row(ids[i]);
  return out;
}

}  // namespace

DetectResult detect_landmarks(const Mesh& scan, const geometry::MeshQuery& surface, const FaceModel& model,
                              const DetectOptions& o, const std::string& source) {
  const auto t0 = std::chrono::steady_clock::now();
  DetectResult r;
  // The shape modes, then the model's expressions (if any) as further modes: a scan may smile.
  const int K_id = o.max_modes < 0 ? int(model.modes.size()) : std::min<int>(o.max_modes, int(model.modes.size()));
  std::vector<const Eigen::MatrixXd*> modes;
  for (int j = 0; j < K_id; ++j) modes.push_back(&model.modes[std::size_t(j)].D);
  for (const auto& e : model.expressions) modes.push_back(&e.D);
  const int K = int(modes.size());
  const double unit = (model.mean.units.empty() ? 1e-3 : metres_per_unit(model.mean.units)) /
                      (scan.units.empty() ? 1e-3 : metres_per_unit(scan.units));  // model units -> scan units
  const Mesh& mean = model.mean;
  const IbugLayout layout = completed(model.ibug68);
  const FaceFrame mf = face_frame(mean.V, mean.F, layout);
  const Eigen::Vector3d nose_model = layout[30]->on(mean.V, mean.F).transpose();
  const double h_model = (layout[27]->on(mean.V, mean.F) - layout[8]->on(mean.V, mean.F)).norm();

  // The scan's principal axes: the face is tallest along the first and flattest along the third.
  const Eigen::RowVector3d centre = scan.V.colwise().mean();
  const Eigen::MatrixXd C = scan.V.rowwise() - centre;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C.transpose() * C / double(C.rows()));
  const Eigen::Vector3d e_tall = eig.eigenvectors().col(2), e_wide = eig.eigenvectors().col(1), e_flat = eig.eigenvectors().col(0);

  std::vector<int> ids;
  for (int v = 0; v < mean.V.rows(); v += std::max(1, o.sample_step)) ids.push_back(v);
  const double bound = 0.25 * h_model * unit;
  std::vector<int> coarse_ids;  // the coarse starts need far fewer points
  for (std::size_t i = 0; i < ids.size(); i += 4) coarse_ids.push_back(ids[i]);

  // Coarse starts: "out of the face" is either way along the flattest axis, "up" either way
  // along the tallest (or the widest, for scans wider than tall). Each start puts the model's
  // nose tip on the scan point farthest out near the middle (or above or below it), then a
  // few rounds of similarity ICP.
  // The nose tip for each way out: among scan points within 0.5 h of the centre's axis, the
  // farthest out.
  auto farthest_out = [&](const Eigen::Vector3d& n) {
    double best = -1e300;
    Eigen::Vector3d tip = centre.transpose();
    for (Eigen::Index i = 0; i < scan.V.rows(); ++i) {
      const Eigen::Vector3d p = scan.V.row(i).transpose() - centre.transpose();
      const double along = p.dot(n);
      if ((p - along * n).norm() < 0.5 * h_model * unit && along > best) best = along, tip = scan.V.row(i).transpose();
    }
    return tip;
  };
  const Eigen::Vector3d tips[2] = {farthest_out(e_flat), farthest_out(-e_flat)};
  const Eigen::MatrixXd coarse_V = rows_of(mean.V, coarse_ids);
  struct Start {
    align::RigidTransform T;
    double rms = 1e300;
  };
  std::vector<Start> starts;
  for (int up_axis = 0; up_axis < 2; ++up_axis)
    for (int su : {1, -1})
      for (int sn : {1, -1}) {
        const Eigen::Vector3d n = sn * e_flat, u = su * (up_axis == 0 ? e_tall : e_wide);
        Eigen::Matrix3d S;
        S.col(0) = u.cross(n);
        S.col(1) = u;
        S.col(2) = n;
        align::RigidTransform T;
        T.R = S * mf.axes.transpose();
        T.scale = unit;
        const Eigen::Vector3d& tip = tips[sn > 0 ? 0 : 1];
        // The farthest-out point may be the chin or hair: also start 0.15 h and 0.3 h above
        // and below it.
        for (double shift : {0.0, 0.15, -0.15, 0.3, -0.3}) {
          T.t = tip + shift * h_model * unit * u - T.scale * (T.R * nose_model);
          Start st{T, 1e300};
          for (int it = 0; it < 8; ++it) {
            const Matches m = match(surface, st.T.apply(coarse_V), coarse_ids, bound, unit);
            if (m.vertex.size() < 50) break;
            st.rms = m.score;
            st.T = align::weighted_procrustes(rows_of(mean.V, m.vertex), m.target, {}, true);
          }
          starts.push_back(st);
        }
      }
  const auto best = std::min_element(starts.begin(), starts.end(), [](const Start& a, const Start& b) { return a.rms < b.rms; });
  if (best->rms > 1e299) throw Error(source + ": no pose of the face model fits the scan (is it a face, and in known units?)");
  r.start = int(best - starts.begin());
  align::RigidTransform T = best->T;

  // The full fit: similarity and shape in turn, each on the current trimmed matches.
  Eigen::VectorXd c = Eigen::VectorXd::Zero(K);
  Eigen::MatrixXd X = mean.V;
  const double w = 1 / (o.sigma_mm * o.sigma_mm);
  for (int it = 0; it < o.iterations; ++it) {
    const Matches m = match(surface, T.apply(rows_of(X, ids)), ids, bound, unit);
    if (m.vertex.size() < 50) break;
    r.fit_rms = m.rms;
    T = align::weighted_procrustes(rows_of(X, m.vertex), m.target, {}, true);
    if (K == 0) continue;
    // Shape: the matches taken back into the model's frame; a ridge regression on the modes.
    const align::RigidTransform inv = T.inverse();
    Eigen::MatrixXd A = Eigen::MatrixXd::Identity(K, K);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(K);
    Eigen::MatrixXd B(3, K);
    for (std::size_t i = 0; i < m.vertex.size(); ++i) {
      const int v = m.vertex[i];
      const Eigen::Vector3d p = inv.apply(Eigen::Vector3d(m.target.row(Eigen::Index(i)).transpose()));
      for (int j = 0; j < K; ++j) B.col(j) = modes[std::size_t(j)]->row(v).transpose();
      A.noalias() += w * B.transpose() * B;
      b.noalias() += w * B.transpose() * (p - mean.V.row(v).transpose());
    }
    c = A.ldlt().solve(b);
    X = mean.V;
    for (int j = 0; j < K; ++j) X += c[j] * *modes[std::size_t(j)];
  }
  r.pose = T;
  r.coefficients = c;
  r.fitted.V = T.apply(X);
  r.fitted.F = mean.F;
  r.fitted.units = scan.units;

  // The 48 points: template vertices 0..47 of the fitted model, moved by the model's local
  // misfit (the mean offset to the scan of the fitted vertices within 0.05 h: a non-rigid
  // touch the modes cannot give) and snapped to the scan. The confidence: how closely the
  // fitted model lies on the scan within 0.08 h of each point, and how much of it the scan covers.
  const double h = h_model * T.scale;  // the face size on the scan
  for (int k = 0; k < landmarks::kCount; ++k) {
    double ss = 0;
    int n = 0, missing = 0;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    int n_off = 0;
    for (Eigen::Index v = 0; v < mean.V.rows(); ++v) {
      const double dist = (mean.V.row(v) - mean.V.row(k)).norm();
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
    const Eigen::Vector3d p = r.fitted.V.row(k).transpose() + (n_off ? Eigen::Vector3d(offset / n_off) : Eigen::Vector3d::Zero());
    // Snapped as the truth is defined (the closest scan point), but a point the scan does
    // not reach must not snap through the head to its far side: the closest among points
    // not behind it (probed from p moved out of the face).
    const Eigen::Vector3d out_dir = T.R * mf.axes.col(2);
    Eigen::Vector3d snapped = p;
    double best_d = 1e300;
    for (double delta : {0.0, 0.05, 0.1, 0.2}) {
      const auto sp = surface.closest_point(p + delta * h * out_dir);
      if (!sp) continue;
      const double d = (sp->point - p).norm();
      if ((sp->point - p).dot(out_dir) > -0.02 * h && d < best_d) best_d = d, snapped = sp->point;
    }
    if (best_d > 1e299)
      if (const auto sp = surface.closest_point(p)) snapped = sp->point;
    r.landmarks.P.row(k) = snapped.transpose();
    const double rms = n ? std::sqrt(ss / n) : 0.05 * h;
    r.local_rms[std::size_t(k)] = rms;
    const double covered = double(n) / double(std::max(1, n + missing));
    r.confidence[std::size_t(k)] = covered * std::exp(-std::pow(rms / (0.01 * h), 2));
  }
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace facerig::reconstruct
