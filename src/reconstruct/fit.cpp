#include "reconstruct/fit.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <chrono>
#include <cmath>

#include "core/error.h"
#include "landmarks/ibug68.h"

namespace facerig::reconstruct {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// One landmark's model point as a linear function of the coefficients: X = m + B c.
struct LinearPoint {
  Eigen::Vector3d m;
  Eigen::Matrix<double, 3, Eigen::Dynamic> B;
};

// Columns: the first K modes, O feature offsets (3 per feature: `feature` >= 0 has its own
// identity block), then the first E expressions.
LinearPoint linear_point(const FaceModel& model, int K, int E, const TemplatePoint& p, int O, int feature) {
  LinearPoint lp;
  lp.m = p.on(model.mean.V, model.mean.F).transpose();
  lp.B = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, K + O + E);
  for (int j = 0; j < K; ++j) lp.B.col(j) = p.on(model.modes[std::size_t(j)].D, model.mean.F).transpose();
  if (feature >= 0) lp.B.block<3, 3>(0, K + 3 * feature).setIdentity();
  for (int e = 0; e < E; ++e) lp.B.col(K + O + e) = p.on(model.expressions[std::size_t(e)].D, model.mean.F).transpose();
  return lp;
}

LinearPoint linear_vertex(const FaceModel& model, int K, int E, int v, int O) {
  LinearPoint lp;
  lp.m = model.mean.V.row(v).transpose();
  lp.B = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, K + O + E);
  for (int j = 0; j < K; ++j) lp.B.col(j) = model.modes[std::size_t(j)].D.row(v).transpose();
  for (int e = 0; e < E; ++e) lp.B.col(K + O + e) = model.expressions[std::size_t(e)].D.row(v).transpose();
  return lp;
}

// The jaw outline's points move along the jaw as the head turns (data/template/ibug68.json's
// "contour": 1-6 and 12-17, not the chin's fixed points).
bool is_marched(int number) { return template_contour().contains(number); }

// Pixel Jacobian of the projection with respect to the camera-frame point.
Eigen::Matrix<double, 2, 3> projection_jacobian(const Camera& cam, const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 2, 3> J = Eigen::Matrix<double, 2, 3>::Zero();
  if (cam.kind == Camera::Kind::orthographic) {
    J(0, 0) = cam.scale;
    J(1, 1) = -cam.scale;
  } else {
    const double z = p.z();
    J(0, 0) = -cam.focal / z;
    J(0, 2) = cam.focal * p.x() / (z * z);
    J(1, 1) = cam.focal / z;
    J(1, 2) = -cam.focal * p.y() / (z * z);
  }
  return J;
}

}  // namespace

Eigen::Vector2d Camera::project(const Eigen::Vector3d& X) const {
  const Eigen::Vector3d p = R * X + t;
  if (kind == Kind::orthographic) return {cx + scale * p.x(), cy - scale * p.y()};
  return {cx + focal * p.x() / (-p.z()), cy - focal * p.y() / (-p.z())};
}

Eigen::Vector3d Camera::towards_camera(const Eigen::Vector3d& X) const {
  if (kind == Kind::orthographic) return R.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d centre = -R.transpose() * t;
  return (centre - X).normalized();
}

Eigen::Vector3d Camera::yaw_pitch_roll() const {
  const double deg = 180.0 / M_PI;
  return {std::atan2(R(0, 2), R(2, 2)) * deg, std::asin(std::clamp(-R(1, 2), -1.0, 1.0)) * deg,
          std::atan2(R(1, 0), R(1, 1)) * deg};
}

double coefficient_norm_p99(int K) {
  if (K <= 0) return 0;
  const double k = K, z = 2.3263478740408408;  // the standard normal's 99th percentile
  const double a = 2 / (9 * k);
  return std::sqrt(k * std::pow(1 - a + z * std::sqrt(a), 3));
}

Eigen::MatrixXd model_shape(const FaceModel& model, const Eigen::VectorXd& c) {
  Eigen::MatrixXd V = model.mean.V;
  for (Eigen::Index j = 0; j < c.size(); ++j) V += c[j] * model.modes[std::size_t(j)].D;
  return V;
}

FaceFrame face_frame(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const IbugLayout& layout) {
  const IbugLayout full = completed(layout);
  auto at = [&](int number) { return full[landmarks::ibug::ibug_index(number)]->on(V, F).transpose().eval(); };
  using namespace landmarks::ibug;
  const Eigen::Vector3d R = at(kEyeOuterR), L = at(kEyeOuterL), N = at(kNoseBridge), C = at(kChin);
  FaceFrame f;
  f.axes = landmarks::face_axes(R, L, N, C).transpose();  // columns: left, up, out
  f.origin = (R + L) / 2;
  return f;
}

FitResult fit_to_landmarks(const FaceModel& model, const landmarks::Points2D& points, int width, int height,
                           const FitOptions& o, const std::string& source) {
  const auto t0 = std::chrono::steady_clock::now();
  const int K = o.max_modes < 0 ? int(model.modes.size()) : std::min<int>(o.max_modes, int(model.modes.size()));
  const int E = o.expressions ? int(model.expressions.size()) : 0;
  // Feature offsets (FitOptions::feature_offsets): 3 unknowns per feature, between the modes
  // and the expressions.
  const int O = o.feature_offsets ? 3 * landmarks::ibug::kFeatureCount : 0;
  double tau = o.feature_offset_tau;
  if (O && !(tau > 0)) throw Error(source + ": feature_offset_tau must be positive");
  const int Q = K + O + E;
  if (!(o.sigma > 0) || !(o.sigma_min > 0) || o.sigma_max < o.sigma_min || !(o.expression_sigma > 0))
    throw Error(source + ": the fit's noise levels must be positive (sigma, sigma_min <= sigma_max, expression_sigma)");
  if (o.camera == Camera::Kind::perspective && !(o.focal > 0))
    throw Error(source + ": a perspective camera needs its focal length in pixels (FitOptions::focal)");
  const IbugLayout layout = completed(model.ibug68);
  const Eigen::Index n = points.P.rows();

  FitResult r;
  r.observed.resize(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = points.P(i, 0), y = points.P(i, 1);
    if (!std::isfinite(x) || !std::isfinite(y) || x < 0 || y < 0 || x > width + 1 || y > height + 1)
      throw Error(source + ": landmark " + std::to_string(points.ibug[std::size_t(i)]) + " (" + std::to_string(x) +
                  ", " + std::to_string(y) + ") lies outside the " + std::to_string(width) + "x" +
                  std::to_string(height) + " image");
    r.observed.row(i) << x - 0.5, y - 0.5;  // 300-W is 1-based
  }
  r.ibug = points.ibug;
  auto row_of = [&](int ibug) {
    for (std::size_t i = 0; i < r.ibug.size(); ++i)
      if (r.ibug[i] == ibug) return Eigen::Index(i);
    return Eigen::Index(-1);
  };
  const Eigen::Index re = row_of(37), le = row_of(46);
  if (re < 0 || le < 0) throw Error(source + ": the outer eye corners (iBUG 37, 46) are needed");
  const double eye_px = (r.observed.row(re) - r.observed.row(le)).norm();
  if (eye_px < 2) throw Error(source + ": the landmarks are degenerate (the eye corners are " + std::to_string(eye_px) + " px apart)");
  r.sigma_px = o.sigma * eye_px;

  // The fixed model points, and for each contour point the candidates of its outline: the
  // mean's vertices in a 5 mm band across the frontal jaw line through it (perpendicular to
  // the line, from 0.25 h inside to 0.1 h outside), and its outward direction in the model.
  const Mesh& mean = model.mean;
  const FaceFrame frame = face_frame(mean.V, mean.F, layout);
  auto layout_point = [&](int number) { return layout[landmarks::ibug::ibug_index(number)]->on(mean.V, mean.F).transpose().eval(); };
  const double h = (layout_point(landmarks::ibug::kNoseBridge) - layout_point(landmarks::ibug::kChin)).norm();
  const Eigen::Matrix<double, 3, 2> xy = frame.axes.leftCols<2>();
  std::vector<LinearPoint> lp(static_cast<std::size_t>(n)), fixed(static_cast<std::size_t>(n));
  // Each band's vertices as linear functions of the coefficients, built once: marching then
  // costs a few hundred small products, not the whole face.
  std::vector<std::vector<std::pair<int, LinearPoint>>> candidates(static_cast<std::size_t>(n));
  std::vector<Eigen::Vector3d> outward(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
  using landmarks::ibug::ibug_index, landmarks::ibug::kJawFirst, landmarks::ibug::kJawLast, landmarks::ibug::kChin;
  Eigen::Matrix2Xd jaw(2, kJawLast);  // column ibug_index(k): jaw point k
  for (int k = kJawFirst; k <= kJawLast; ++k) jaw.col(Eigen::Index(ibug_index(k))) = xy.transpose() * (layout_point(k) - frame.origin);
  const Eigen::Vector2d jaw_centre =
      (jaw.col(Eigen::Index(ibug_index(kJawFirst))) + jaw.col(Eigen::Index(ibug_index(kJawLast))) + jaw.col(Eigen::Index(ibug_index(kChin)))) / 3;
  for (Eigen::Index i = 0; i < n; ++i) {
    const int ib = r.ibug[std::size_t(i)];
    fixed[std::size_t(i)] = lp[std::size_t(i)] = linear_point(model, K, E, *layout[ibug_index(ib)], O, O ? landmarks::ibug::feature_of(ib) : -1);
    if (!is_marched(ib)) continue;
    const int k = int(ibug_index(ib));  // its jaw column; neighbours clamped to the jaw's ends
    const Eigen::Vector2d tg = (jaw.col(std::min(k + 1, int(ibug_index(kJawLast)))) - jaw.col(std::max(k - 1, 0))).normalized();
    Eigen::Vector2d nrm(tg.y(), -tg.x());
    if (nrm.dot(jaw.col(k) - jaw_centre) < 0) nrm = -nrm;
    outward[std::size_t(i)] = xy * nrm;
    const double depth = frame.axes.col(2).dot(layout_point(ib) - frame.origin);
    for (Eigen::Index v = 0; v < mean.V.rows(); ++v) {
      const Eigen::Vector3d q = mean.V.row(v).transpose() - frame.origin;
      const Eigen::Vector2d d = xy.transpose() * q - jaw.col(k);
      const double w = frame.axes.col(2).dot(q);
      if (std::abs(d.dot(tg)) < 0.02 * h && d.dot(nrm) > -0.25 * h && d.dot(nrm) < 0.1 * h && w > depth - 0.1 * h &&
          w < depth + 0.4 * h)
        candidates[std::size_t(i)].emplace_back(int(v), linear_vertex(model, K, E, int(v), O));
    }
  }

  // Initial camera: an affine camera fitted to the mean's fixed points, made scaled-orthographic.
  {
    Eigen::MatrixXd A(n, 4);
    Eigen::MatrixXd b(n, 2);
    for (Eigen::Index i = 0; i < n; ++i) {
      A.row(i) << lp[std::size_t(i)].m.transpose(), 1;
      b.row(i) << r.observed(i, 0) - width / 2.0, height / 2.0 - r.observed(i, 1);
    }
    const Eigen::MatrixXd X = A.colPivHouseholderQr().solve(b);  // 4 by 2
    Eigen::Matrix<double, 2, 3> M = X.topRows(3).transpose();
    Eigen::JacobiSVD<Eigen::Matrix<double, 2, 3>> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix<double, 2, 3> rows = svd.matrixU() * Eigen::Matrix<double, 2, 3>::Identity() * svd.matrixV().transpose();
    Camera& c = r.camera;
    c.R.row(0) = rows.row(0);
    c.R.row(1) = rows.row(1);
    c.R.row(2) = rows.row(0).cross(rows.row(1));
    c.scale = svd.singularValues().mean();
    if (!(c.scale > 0)) throw Error(source + ": the landmarks are degenerate (no camera fits them)");
    c.t << X(3, 0) / c.scale, X(3, 1) / c.scale, 0;
    c.cx = width / 2.0;
    c.cy = height / 2.0;
    if (o.camera == Camera::Kind::perspective) {
      c.kind = Camera::Kind::perspective;
      c.focal = o.focal;
      // The same image size at the face's centre: depth f / s in front of the camera.
      const Eigen::Vector3d centre = c.R * frame.origin;
      c.t.z() = -o.focal / c.scale - centre.z();
    }
  }

  // The unknowns: camera (rotation, translation; ortho: tx, ty, log scale), then the Q = K + E
  // linear coefficients (identity modes, then expression weights).
  Eigen::VectorXd coef = Eigen::VectorXd::Zero(Q);
  r.contour_vertex.assign(std::size_t(n), -1);
  const bool ortho = o.camera == Camera::Kind::orthographic;
  const int P = 3 + 3 + Q;
  // Per-landmark noise factors: the jaw line is the least precise (an outline, marked by eye).
  Eigen::VectorXd factor(n);
  for (Eigen::Index i = 0; i < n; ++i)
    factor[i] = landmarks::ibug::on_jaw_line(r.ibug[std::size_t(i)]) ? o.contour_sigma_factor : 1.0;
  // The jaw line is an outline: an annotator (or a detector) puts its points where the eye finds
  // the edge, spaced by eye, so where along the outline a point lies says little about which skin
  // point it is. Its error is split across and along the observed outline (the tangent through
  // its neighbours) and the part along it weighs `jaw_slide` as much. Measured on a sim-dev SFM
  // photo: the jaw points' errors were 7-14 px along the outline and under 3 px across it.
  std::vector<Eigen::Matrix2d> frame_of(static_cast<std::size_t>(n), Eigen::Matrix2d::Identity());
  Eigen::VectorXd dof = Eigen::VectorXd::Constant(n, 2);  // degrees of freedom of each landmark's residual
  if (!(o.jaw_slide >= 0 && o.jaw_slide <= 1)) throw Error(source + ": jaw_slide must lie in [0, 1]");
  for (Eigen::Index i = 0; i < n; ++i) {
    const int ib = r.ibug[std::size_t(i)];
    if (!landmarks::ibug::on_jaw_line(ib) || ib == landmarks::ibug::kChin || o.jaw_slide == 1) continue;
    const Eigen::Index a = row_of(std::max(ib - 1, int(landmarks::ibug::kJawFirst)));
    const Eigen::Index b = row_of(std::min(ib + 1, int(landmarks::ibug::kJawLast)));
    if (a < 0 || b < 0 || (r.observed.row(b) - r.observed.row(a)).norm() < 1e-6) continue;
    const Eigen::Vector2d tg = (r.observed.row(b) - r.observed.row(a)).transpose().normalized();
    frame_of[std::size_t(i)] << -tg.y(), tg.x(), o.jaw_slide * tg.x(), o.jaw_slide * tg.y();
    dof[i] = 1 + o.jaw_slide * o.jaw_slide;
  }
  Eigen::VectorXd weight(n);
  Eigen::VectorXd robust = Eigen::VectorXd::Ones(n);  // per-landmark Cauchy weights (1: trusted)
  const double expr_w = 1 / o.expression_sigma;

  // Landmark i of the model with coefficients c, projected (pixels).
  auto projected = [&](const Camera& cam, const Eigen::VectorXd& c, const std::vector<LinearPoint>& pts, Eigen::Index i) {
    return cam.project(pts[std::size_t(i)].m + pts[std::size_t(i)].B * c);
  };
  auto residuals = [&](const Camera& cam, const Eigen::VectorXd& c, std::vector<LinearPoint>& pts) {
    Eigen::VectorXd res(2 * n + Q);
    for (Eigen::Index i = 0; i < n; ++i)
      res.segment<2>(2 * i) = weight[i] * frame_of[std::size_t(i)] * (projected(cam, c, pts, i) - r.observed.row(i).transpose());
    res.segment(2 * n, K) = c.head(K);
    if (O) res.segment(2 * n + K, O) = c.segment(K, O) / (tau * h);
    res.tail(E) = expr_w * c.tail(E);
    return res;
  };
  // One buffer for every Jacobian: at ~200 kB a fresh one per step was an mmap and its page
  // faults, which cost more than the arithmetic.
  Eigen::MatrixXd J_buffer(2 * n + Q, P);
  auto jacobian = [&](const Camera& cam, const Eigen::VectorXd& c, std::vector<LinearPoint>& pts) -> const Eigen::MatrixXd& {
    Eigen::MatrixXd& J = J_buffer;
    J.setZero();
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& q = pts[std::size_t(i)];
      const Eigen::Vector3d X = q.m + q.B * c;
      const Eigen::Vector3d RX = cam.R * X;
      const Eigen::Vector3d p = RX + cam.t;
      const Eigen::Matrix2d W = weight[i] * frame_of[std::size_t(i)];
      const Eigen::Matrix<double, 2, 3> Jp = W * projection_jacobian(cam, p);
      J.block<2, 3>(2 * i, 0) = Jp * (-skew(RX));
      if (ortho) {
        J.block<2, 2>(2 * i, 3) = Jp.leftCols<2>();
        J.block<2, 1>(2 * i, 5) = W * Eigen::Vector2d(cam.scale * p.x(), -cam.scale * p.y());
      } else {
        J.block<2, 3>(2 * i, 3) = Jp;
      }
      J.block(2 * i, 6, 2, Q) = Jp * cam.R * q.B;
    }
    J.block(2 * n, 6, K, K).setIdentity();
    if (O) J.block(2 * n + K, 6 + K, O, O).diagonal().setConstant(1 / (tau * h));
    J.bottomRightCorner(E, E).diagonal().setConstant(expr_w);
    return J;
  };

  // J^T J: the landmark rows by one symmetric rank update, plus the diagonal prior rows.
  auto normal_matrix = [&](const Eigen::MatrixXd& J) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(P, P);
    H.selfadjointView<Eigen::Lower>().rankUpdate(J.topRows(2 * n).transpose());
    H.triangularView<Eigen::StrictlyUpper>() = H.transpose();
    H.diagonal().tail(Q) += J.bottomRightCorner(Q, Q).diagonal().cwiseAbs2();
    return H;
  };

  // One fit at the current noise: landmark marching rounds, each a Levenberg-Marquardt solve
  // (expression weights projected into [0, 1] after every step).
  auto fit_once = [&](int rounds) {
    for (Eigen::Index i = 0; i < n; ++i) weight[i] = std::sqrt(robust[i]) / (r.sigma_px * factor[i]);
    for (int round = 0; round < std::max(1, rounds); ++round) {
      // Landmark marching: a contour point on the side turned away from the camera is the
      // outline of its band (the candidate outermost in the image); on the near side and at the
      // chin it stays the model's point.
      for (Eigen::Index i = 0; i < n; ++i) {
        const auto si = std::size_t(i);
        r.contour_vertex[si] = -1;
        lp[si] = fixed[si];
        if (candidates[si].empty()) continue;
        const Eigen::Vector3d X = fixed[si].m + fixed[si].B * coef;
        if (outward[si].dot(r.camera.towards_camera(X)) >= 0) continue;
        const Eigen::Vector2d out = (r.camera.project(X + 0.05 * h * outward[si]) - r.camera.project(X)).normalized();
        const std::pair<int, LinearPoint>* best = nullptr;
        double best_d = -1e300;
        for (const auto& cand : candidates[si]) {
          const double d = r.camera.project(cand.second.m + cand.second.B * coef).dot(out);
          if (d > best_d) best_d = d, best = &cand;
        }
        r.contour_vertex[si] = best->first;
        lp[si] = best->second;
      }
      double mu = 1e-3;
      Eigen::VectorXd res = residuals(r.camera, coef, lp);
      double cost = res.squaredNorm();
      bool converged = false;
      for (int it = 0; it < o.iterations && !converged; ++it) {
        const Eigen::MatrixXd& J = jacobian(r.camera, coef, lp);
        Eigen::MatrixXd H = normal_matrix(J);
        Eigen::VectorXd g = J.transpose() * res;
        // Expression weights held at a bound they are pushed against leave the step (an active
        // set): a step into the bound, clamped back, would only be refused again and again.
        for (int e = 0; e < E; ++e) {
          const int k = 6 + K + O + e;
          const double w = coef[K + O + e];
          if ((w <= 0 && g[k] > 0) || (w >= 1 && g[k] < 0)) {
            H.row(k).setZero();
            H.col(k).setZero();
            H(k, k) = 1;
            g[k] = 0;
          }
        }
        bool improved = false;
        for (int tries = 0; tries < 8 && !improved; ++tries) {
          Eigen::MatrixXd Hd = H;
          Hd.diagonal() += mu * H.diagonal().cwiseMax(1e-9);
          const Eigen::VectorXd step = -Hd.ldlt().solve(g);
          if (!step.allFinite()) break;
          Camera cam = r.camera;
          const Eigen::Vector3d omega = step.head<3>();
          if (omega.norm() > 0) cam.R = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix() * cam.R;
          if (ortho) {
            cam.t.x() += step[3];
            cam.t.y() += step[4];
            cam.scale *= std::exp(step[5]);
          } else {
            cam.t += step.segment<3>(3);
          }
          Eigen::VectorXd c = coef + step.tail(Q);
          c.tail(E) = c.tail(E).cwiseMax(0.0).cwiseMin(1.0);  // blendshapes: between none and full
          const Eigen::VectorXd res2 = residuals(cam, c, lp);
          const double cost2 = res2.squaredNorm();
          if (cost2 < cost) {
            improved = true;
            r.camera = cam;
            coef = c;
            const double gain = cost - cost2;
            res = res2;
            cost = cost2;
            mu = std::max(1e-7, mu / 3);
            converged = gain < 1e-7 * cost;
          } else {
            mu *= 4;
          }
        }
        if (!improved) break;
      }
    }
  };

  // What the landmarks determine: per unknown, diag(H^-1 H_data), the share of its estimate
  // that comes from the data rather than the prior (H_data: H without the prior's diagonal).
  // Their sum is the degrees of freedom the fit uses. The noise the residuals show is their sum
  // of squares (each landmark in its own noise units) over the degrees of freedom left,
  // 2n - tr(H^-1 H_data); the feature offsets' share is MacKay's gamma for their spread.
  struct Measured {
    double noise_px = 0;
    double offsets_determined = 0;
  };
  auto measure = [&] {
    const Eigen::VectorXd res = residuals(r.camera, coef, lp);
    const Eigen::MatrixXd& J = jacobian(r.camera, coef, lp);
    const Eigen::MatrixXd H = normal_matrix(J);
    Eigen::MatrixXd H_data = H;
    H_data.diagonal().tail(Q) -= J.bottomRightCorner(Q, Q).diagonal().cwiseAbs2();
    const Eigen::VectorXd determined = H.ldlt().solve(H_data).diagonal();
    double ss = 0;
    for (Eigen::Index i = 0; i < n; ++i) ss += (res.segment<2>(2 * i) * r.sigma_px).squaredNorm();
    Measured m;
    m.noise_px = std::sqrt(ss / std::max(1.0, robust.dot(dof) - determined.sum()));
    m.offsets_determined = determined.segment(6 + K, O).sum();
    return m;
  };

  // Empirical Bayes: fit, measure the noise, refit with it until it settles; then, while the
  // identity lies outside the model's 99 % region, strengthen the prior (noise x 1.3).
  r.coefficient_norm_p99 = coefficient_norm_p99(K);
  const double lo = o.sigma_min * eye_px, hi = o.sigma_max * eye_px;
  bool strengthened = false;
  bool tau_moved = false;
  for (int pass = 0; pass < 16; ++pass) {
    // A refit starts from the last one: its contour is nearly settled.
    fit_once(pass == 0 ? o.contour_rounds : std::min(2, o.contour_rounds));
    ++r.passes;
    const Measured m = measure();
    r.noise_px = m.noise_px;
    if (O) {
      // MacKay's update of the offsets' spread: their sum of squares over the number of offset
      // parameters the landmarks determine.
      const double next = std::clamp(coef.segment(K, O).norm() / std::sqrt(std::max(m.offsets_determined, 0.5)) / h, 0.002, 0.1);
      tau_moved = std::abs(next - tau) > 0.1 * tau;
      tau = next;
    }
    if (o.robust_c > 0) {
      // Landmarks far off the fitted face (another annotation convention, a detector's slip)
      // lose weight for the next pass: Cauchy weights on the residual in noise units.
      for (Eigen::Index i = 0; i < n; ++i) {
        const double e = (projected(r.camera, coef, lp, i) - r.observed.row(i).transpose()).norm() / factor[i];
        robust[i] = 1 / (1 + std::pow(e / (o.robust_c * std::max(r.noise_px, lo)), 2));
      }
    }
    if (o.plausible && coef.head(K).norm() > r.coefficient_norm_p99 && r.sigma_px < hi) {
      r.sigma_px = std::min(hi, 1.3 * r.sigma_px);
      strengthened = true;  // from here on the prior is never weakened again
      continue;
    }
    // The robust weights, and the offsets' spread while it moves, need refits of their own.
    const bool reweighting = (o.robust_c > 0 && pass < 2) || (tau_moved && pass < 8);
    if ((!o.estimate_sigma || strengthened || pass >= 4) && !reweighting) break;
    const double next = o.estimate_sigma && !strengthened ? std::clamp(r.noise_px, lo, hi) : r.sigma_px;
    if (std::abs(next - r.sigma_px) < 0.05 * r.sigma_px && !reweighting) break;
    r.sigma_px = next;
  }

  r.coefficients = coef.head(K);
  r.expression_weights = coef.tail(E);
  if (O) {
    r.feature_offset_tau = tau;
    r.feature_offsets = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(coef.data() + K, O / 3, 3);
  }
  for (int e = 0; e < E; ++e) r.expression_names.push_back(model.expressions[std::size_t(e)].name);
  r.V_neutral = model_shape(model, r.coefficients);
  r.V = r.V_neutral;
  for (int e = 0; e < E; ++e) r.V += r.expression_weights[e] * model.expressions[std::size_t(e)].D;
  r.projected.resize(n, 2);
  Eigen::VectorXd face_coef = coef;  // the face's own points: without the features' offsets
  face_coef.segment(K, O).setZero();
  for (Eigen::Index i = 0; i < n; ++i) r.projected.row(i) = projected(r.camera, face_coef, lp, i).transpose();
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace facerig::reconstruct
