// Automatic landmarks: the 48 points found on a raw scan by fitting a face model in template
// topology to it (a coarse pose from the scan's geometry, then pose, shape coefficients and
// expression weights by Gauss-Newton from several candidates), read off the fitted model and
// snapped to the scan. docs/landmarks-detect.md says how, and how well.
#pragma once
#include <array>
#include <string>

#include "align/rigid.h"
#include "core/mesh.h"
#include "geometry/mesh_query.h"
#include "landmarks/facerig48.h"
#include "reconstruct/model.h"

namespace facerig::reconstruct {

/// The largest weight an expression takes in the fit (weights lie in [0, this]).
constexpr double kMaxExpressionWeight = 1.5;

struct DetectOptions {
  int iterations = 30;      // Gauss-Newton rounds of the final fit
  // ... the first of them on every second sampled vertex and scan sample: they bring the fit
  // near, the rest settle it. On sim-dev's 64 detections with 15: own-model mean 0.862 ->
  // 0.864 mm (scans within 0.21 either way), every verdict the same, the final fits 20 % faster.
  int half_iterations = 15;
  int candidates = 3;       // distinct coarse poses given a short fit (each also moved up and down)
  int candidate_iterations = 8;
  // The candidates' short fits use every n-th of the sampled model vertices and every n-th scan
  // sample: they only choose the finalists. On sim-dev's 64 detections 8 (against 4 before):
  // every verdict the same, own-model mean 0.992 -> 0.973 mm (some scans better, some worse
  // by up to 0.34), the candidates' phase about 46 % faster.
  int candidate_step = 8;
  int finalists = 2;        // the best candidates fitted to the end
  // The `finalists` best candidates are also tried from their start with the jaw-opening
  // expression at this weight (0: not): from a closed mouth the fit does not open a wide one
  // (detect.cpp, open_jaw_twins).
  double open_jaw = 0.5;
  int max_modes = -1;       // shape modes used (-1: all)
  double sigma_mm = 2.0;    // scan-to-model noise against the model's prior (larger: closer to the mean)
  double expression_l1 = 1.0;  // a Laplace prior on the expression weights, so few act at once (0: none)
  int sample_step = 3;      // every n-th template vertex drives the fit
  // The coarse search's first rounds (every start, rigid ICP on the mean face) use every n-th of
  // its points; the best dozen go on with all. On sim-dev's 64 detections with 3: the
  // own-model mean 0.997 -> 0.992 mm, every verdict the same, the coarse search 215 -> 109 ms.
  int coarse_thin = 3;
  bool estimate_scale = false;  // the scan's units are unknown: its size is searched for too
};

struct DetectResult {
  landmarks::Landmarks landmarks;          // on the scan, its units
  std::array<double, landmarks::kCount> confidence{};  // 0..1: how well the model fits the scan around each point
  std::array<double, landmarks::kCount> local_rms{};   // ... as the RMS scan distance there (scan units)
  /// Where each point was read: the model's own vertex (iBUG points, and constructed ones where
  /// no rule could be applied), landmarks-48.md's rule on the fitted face, or the rule on the
  /// scan (where the rule's ray missed the model).
  enum class Found { model_vertex, rule_on_fitted_face, rule_on_scan };
  std::array<Found, landmarks::kCount> found{};
  align::RigidTransform pose;              // model (mm) -> scan: scale, rotation, translation
  Eigen::VectorXd coefficients;
  Mesh fitted;                             // the fitted model on the scan (template topology)
  Eigen::MatrixXd ibug68;                  // 68 by 3: its iBUG points snapped to the scan (row k: number k + 1)
  Eigen::Matrix3d face_axes = Eigen::Matrix3d::Identity();  // columns: the subject's left, up, out (scan frame)
  double face_size = 0;                    // h (nose bridge to chin) of the fitted face, scan units
  double units_scale = 0;                  // the pose scale the units imply (0: the size was searched for)
  double scan_roughness = 0;               // median |(v - mean of its ring) . n| over the scan (its noise, scan units)
  double fit_rms = 0;                      // trimmed RMS distance model -> scan (scan units)
  int start = -1;                          // which candidate won
  std::string jaw_expression;              // the expression the open-jaw candidates started with ("": none)
  bool started_open = false;               // the winner was one of them
  double ms = 0;
  // When each step ended (ms from the start): the scan's edges and normals, the coarse
  // search, the candidates' short fits, the final fits (the points take the rest).
  std::array<double, 4> ms_phase{};
};

/// "model vertex", "rule on the fitted face", "rule on the scan" (the reports' words).
const char* found_name(DetectResult::Found found);

/// `scan` passed validate_mesh (its `units`, "" taken as mm, say how big the face should be,
/// unless options.estimate_scale); `surface` is its query. Runs its searches in parallel (TBB).
/// Throws facerig::Error naming `source` when no orientation fits.
DetectResult detect_landmarks(const Mesh& scan, const geometry::MeshQuery& surface, const FaceModel& model,
                              const DetectOptions& options, const std::string& source);

}  // namespace facerig::reconstruct
