// Fitting a face model in template topology to 2D iBUG landmarks of one photo: the camera
// pose, the shape coefficients (regularised by the model's variances), the model's expression
// blendshapes, and the jaw contour as a contour (landmark marching), in the manner of eos
// (Huber et al., "A Multiresolution 3D Morphable Face Model and Fitting Framework", VISAPP 2016).
// The landmark noise, which sets how far the prior is trusted, is estimated from the fit's own
// residuals (an empirical-Bayes step: the noise variance is the residual over the degrees of
// freedom the prior leaves), and a fit whose shape lies outside the model's 99 % region is
// refitted with a stronger prior.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "landmarks/pts.h"
#include "reconstruct/model.h"

namespace facerig::reconstruct {

/// Pixel coordinates are continuous, x right, y down, the top-left pixel's centre at
/// (0.5, 0.5) (a .pts file's 1-based x is x - 0.5 here). The camera looks along -z with y up:
/// camera-frame point p = R X + t; orthographic u = cx + s p_x, v = cy - s p_y; perspective
/// u = cx + f p_x / (-p_z), v = cy - f p_y / (-p_z).
struct Camera {
  enum class Kind { orthographic, perspective };
  Kind kind = Kind::orthographic;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1;  // orthographic: pixels per model unit
  double focal = 0;  // perspective: pixels
  double cx = 0, cy = 0;

  Eigen::Vector2d project(const Eigen::Vector3d& X) const;
  /// Unit direction from the model point X towards the camera, in model coordinates.
  Eigen::Vector3d towards_camera(const Eigen::Vector3d& X) const;
  /// Yaw, pitch, roll in degrees for R = Ry(yaw) Rx(pitch) Rz(roll).
  Eigen::Vector3d yaw_pitch_roll() const;
};

struct FitOptions {
  Camera::Kind camera = Camera::Kind::orthographic;
  double focal = 0;            // perspective: the focal length in pixels (required)
  double sigma = 0.02;         // landmark noise, as a fraction of the outer eye corners' distance in pixels
                               // (the starting value when estimate_sigma)
  bool estimate_sigma = true;  // re-estimate the noise from the residuals, kept within [sigma_min, sigma_max]
  double sigma_min = 0.006, sigma_max = 0.06;
  double contour_sigma_factor = 3;  // the jaw line's noise relative to the inner points'
  double jaw_slide = 0.2;      // the jaw line's points (not the chin) slide along it: their error along the
                               // observed outline weighs this fraction of their error across it (1: fixed points)
  int max_modes = -1;          // use the first N modes (-1: all)
  bool expressions = true;     // solve the model's expression blendshapes too (when it has them)
  double expression_sigma = 0.3;  // prior on each expression weight, N(0, s^2) kept in [0, 1]
  double robust_c = 0;         // > 0: Cauchy weights per landmark, scale robust_c x the measured noise
  // Another annotation convention: each feature an annotator marks as one (a brow, an eye, the
  // nose's bridge or base, the outer or inner lips: landmarks::ibug::feature_of) may sit off the
  // model's points by one shared 3D offset, N(0, tau^2 I), so that a convention's shift of a
  // whole feature is not bent into the shape. tau starts at `feature_offset_tau` x h (h: nose
  // bridge to chin of the mean) and is measured from the fit like the noise (empirical Bayes,
  // MacKay's update), kept within [0.002, 0.1] h: landmarks of the model's own convention drive
  // it to the floor. Off by default: on real photos it measures 0.02 h and more, and the face's
  // own points then miss the photo's by more (docs/reconstruct.md).
  bool feature_offsets = false;
  double feature_offset_tau = 0.03;
  bool plausible = true;       // refit with a stronger prior while the shape is outside the model's 99 % region
  int contour_rounds = 6;      // landmark marching: re-choose the contour vertices this often
  int iterations = 12;         // Gauss-Newton steps per round
};

/// The 99th percentile of the norm of K independent N(0, 1) coefficients (the chi distribution's,
/// by the Wilson-Hilferty approximation, within 0.1 % for K >= 5): a fitted shape whose
/// coefficient norm (its Mahalanobis distance from the mean) exceeds it is implausible.
double coefficient_norm_p99(int K);

struct FitResult {
  Eigen::VectorXd coefficients;  // one per mode used, N(0, 1) units
  Eigen::VectorXd expression_weights;     // one per model expression (empty when none fitted), in [0, 1]
  std::vector<std::string> expression_names;
  Camera camera;
  Eigen::MatrixXd V;             // #V by 3 fitted face, model frame and units: identity and expressions
  Eigen::MatrixXd V_neutral;     // #V by 3 the same face without its expressions
  std::vector<int> ibug;         // iBUG number of each landmark used
  Eigen::MatrixX2d observed;     // the landmarks (continuous pixels), one row per `ibug`
  Eigen::MatrixX2d projected;    // the fitted model's points projected
  std::vector<int> contour_vertex;  // per `ibug` row: the marched contour vertex, or -1
  double sigma_px = 0;           // the landmark noise the final fit assumed
  double noise_px = 0;           // the noise the residuals show (their RMS over the free degrees of freedom)
  double feature_offset_tau = 0;  // feature_offsets: the offsets' spread the fit measured, x h (0: off)
  Eigen::MatrixX3d feature_offsets;  // feature_offsets: #landmarks::ibug::kFeatureCount by 3, model units
  double coefficient_norm_p99 = 0;  // the model's 99 % region for `coefficients.norm()`
  int passes = 0;                // fits run (noise re-estimated, prior strengthened)
  double ms = 0;
  /// |projected - observed| per landmark (pixels).
  Eigen::VectorXd errors() const { return (projected - observed).rowwise().norm(); }
};

/// Fits `model` to `points` of an image width by height pixels. Throws facerig::Error naming
/// `source` when a point lies outside the image or the landmarks are degenerate.
FitResult fit_to_landmarks(const FaceModel& model, const landmarks::Points2D& points, int width, int height,
                           const FitOptions& options, const std::string& source);

/// The model's face for `coefficients` (the first coefficients.size() modes): mean + sum c_j D_j.
Eigen::MatrixXd model_shape(const FaceModel& model, const Eigen::VectorXd& coefficients);

/// A right-handed frame of a face in template topology from its iBUG points: columns x (the
/// subject's left), y (up), z (out of the face), and the origin between the outer eye corners.
struct FaceFrame {
  Eigen::Matrix3d axes;
  Eigen::Vector3d origin;
};
FaceFrame face_frame(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const IbugLayout& layout);

}  // namespace facerig::reconstruct
