// Fitting a face model in template topology to 2D iBUG landmarks of one photo: the camera
// pose, the shape coefficients (regularised by the model's variances) and the jaw contour as
// a contour (landmark marching), in the manner of eos.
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
  double contour_sigma_factor = 3;  // the jaw line's noise relative to the inner points'
  int max_modes = -1;          // use the first N modes (-1: all)
  int contour_rounds = 6;      // landmark marching: re-choose the contour vertices this often
  int iterations = 12;         // Gauss-Newton steps per round
};

struct FitResult {
  Eigen::VectorXd coefficients;  // one per mode used, N(0, 1) units
  Camera camera;
  Eigen::MatrixXd V;             // #V by 3 fitted face, model frame and units
  std::vector<int> ibug;         // iBUG number of each landmark used
  Eigen::MatrixX2d observed;     // the landmarks (continuous pixels), one row per `ibug`
  Eigen::MatrixX2d projected;    // the fitted model's points projected
  std::vector<int> contour_vertex;  // per `ibug` row: the marched contour vertex, or -1
  double sigma_px = 0;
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
