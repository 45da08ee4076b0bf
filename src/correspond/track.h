// Expressions tracked from the neutral: the person's corresponded neutral deformed onto each
// expression scan, so that vertex i stays on the same point of the skin between the landmarks,
// where the paper's per-scan projection can only guess.
//
// A non-rigid ICP on the template mesh itself:
//   E(X) = sum_i w_i |X_i - c_i|^2                      data: point-to-plane targets on the scan
//        + sum_l mu_l |X_l - L_l|^2                     landmarks, weighted by how sure each is
//        + lambda |Lap (X - T(P0))|^2                   thin-plate prior on the displacement
// with c_i the current point projected onto the tangent plane of its closest scan point (so
// skin slides along the surface only as the prior and the landmarks say), matches refused
// over the scan's border, at grazing normals or far away, and lambda lowered step by step from
// stiff to supple. T is the head's rigid motion, found from the landmarks first. The bi-Laplacian
// of the displacement costs nothing for a locally affine motion (a jaw that turns, a head that
// moves), so the prior keeps the skin's local shape without resisting the expression.
// Vertices the scan does not see are never matched: they follow the smooth continuation of what
// it does see, over holes and shadows. Last, matched vertices are put on the scan along their
// normal (no sideways move), so the result lies on the scan like the projection's.
//
// After: B. Amberg, S. Romdhani, T. Vetter, "Optimal Step Nonrigid ICP Algorithms for Surface
// Registration", CVPR 2007 (the stiffness schedule, border and normal rejection);
// M. Botsch, O. Sorkine, "On Linear Variational Surface Deformation Methods", TVCG 2008 (the
// bi-Laplacian prior); Y. Chen, G. Medioni, "Object modelling by registration of multiple range
// images", 1992 (point-to-plane targets).
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "align/rigid.h"
#include "core/mesh.h"
#include "correspond/correspond.h"
#include "landmarks/facerig48.h"

namespace facerig::geometry {
class MeshQuery;
}

namespace facerig::correspond {

struct TrackOptions {
  // lambda of the prior, from stiff to supple, against a data weight of 1 per fine vertex. The
  // first finds the large motion, the last lets the skin fit closely. (The fifth, 10, lowered
  // sim-dev's drift from 0.965 to 0.955 mm once the open-skin landmarks held to the end; a
  // sixth, 3, gave 0.953.)
  std::vector<double> stiffness = {1000, 300, 100, 30, 10};
  int iterations_per_stiffness = 2;  // closest points found anew each time (Gauss-Newton)
  bool reuse_factorization = true;   // later iterations by conjugate gradients on the first's factors
  double landmark_weight = 200;      // mu of a landmark well inside the scan, at the first stiffness
  double landmark_decay = 1;         // mu follows (lambda / first lambda)^decay down the schedule...
  // ... except, with this on, for the landmarks on open skin (landmarks::on_open_skin: brows,
  // forehead, temples, nose bridge, cheeks, mentolabial), which keep their full weight to the
  // end. An edge point (lips, eyelids, contour) is often the last point seen (sim-dev snaps 1-4 mm
  // there, 5-35 mm on the contour); an open-skin click is the skin's point to within the
  // annotator's noise, and the prior alone lets the skin slide 2-3 mm off it (ict-s002 surprise:
  // brow_mid_l 0.5 mm from the truth, tracked 2.8 mm from it). Measured in docs/correspondence.md.
  bool keep_open_skin_landmarks = true;
  bool lip_seam = true;              // closed lips: inner-lip points into the crease first (lip_seam.h)
  int node_steps_back = 2;           // the nodes: this many subdivision steps coarser than the result
  bool cotangent = true;             // the nodes' Laplacian: cotangent weights (else uniform)
  double point_weight = 0.01;        // a little point-to-point beside point-to-plane, for conditioning
  double max_distance = 0.04;        // matches farther than this times h are refused
  double min_normal_cos = 0.5;       // matches whose scan normal turns more than 60 degrees are refused
  double edge_clearance = 0.03;      // a contour landmark this close to the scan's border (times h) has mu -> 0
  double snap_reach = 0.5;           // final move onto the scan along the normal: local edge lengths
  // beta of a weak as-rigid-as-possible term beside the thin plate: each node edge's change
  // against its rest edge turned by its two nodes' rotations, in units of the mean node edge
  // (relative strain). The thin plate costs nothing for a locally affine motion, stretch and shear
  // included; this keeps a little of the skin's metric where the scan says nothing along it.
  // Measured on sim-dev's 27 expression scans (docs/correspondence.md): 0.955 -> 0.943 mm mean
  // drift at 0.05; 0.1 0.945, 0.3 0.980, 1 1.102 (stretch resisted; those with the rotations
  // fitted to unweighted edges); 0: off.
  double arap_weight = 0.05;
};

/// Built once per neutral, reused for every expression. The displacement lives on a coarser
/// level of the same subdivision (the nodes: vertex ids 0..#C-1, which every finer level keeps)
/// and reaches the fine vertices by linear subdivision, so a solve has 3 #C unknowns.
struct TrackPrecomputation {
  Eigen::MatrixXd P0;                // #V by 3 the corresponded neutral
  Eigen::MatrixXi F;                 // #F by 3 its triangles (template topology)
  Eigen::SparseMatrix<double, Eigen::RowMajor> S;  // #V by #C: fine displacement from the nodes'
  Eigen::SparseMatrix<double> LtL;   // #C by #C: Lap^T Lap, Lap the nodes' uniform graph Laplacian
  Eigen::VectorXd mean_edge;         // #V mean length of the edges at each fine vertex
  // The Gauss-Newton matrix's pattern (3 #C square: a 3x3 block per pair of nodes the prior
  // couples), and where each term adds into its values, so that a solve assembles in place.
  Eigen::SparseMatrix<double> H;
  std::vector<int> prior_at;  // per stored entry of LtL (storage order): value index of (3r+d, 3c+d), d = 0..2
  std::vector<int> pair_at;   // per fine vertex, per pair (a, b) of its row of S: value index of (3a, 3b+q), q = 0..2
  std::vector<int> pair_start;  // #V + 1: where each fine vertex's pairs begin in pair_at (3 ints a pair)
  Eigen::MatrixXi node_edges;   // #E by 2 the nodes' edges (a < b)
  std::vector<int> edge_at;     // per edge, per coordinate d: value indices of (a,a), (b,b), (a,b), (b,a) at d
  Eigen::VectorXd edge_weight;  // #E the mean squared node edge over each edge's own: strain, not length
};

/// P0 #V by 3, F #F by 3: the neutral's correspondence, the template subdivided by `steps`
/// (checked: throws when F is not that). The nodes are the level `node_steps_back` steps coarser.
TrackPrecomputation track_precomputation(const Eigen::MatrixXd& P0, const Eigen::MatrixXi& F,
                                         const std::string& steps = "llLL", int node_steps_back = 2,
                                         bool cotangent = false);

struct TrackReport {
  int matched = 0;                  // vertices with a scan match in the last iteration
  int snapped = 0;                  // put on the scan along their normal
  int unseen = 0;                   // left on the smooth continuation (holes, shadows, beyond the edge)
  int flipped = 0;                  // triangles turned over against the neutral's
  std::vector<double> landmark_weight;  // mu of each of the 48 landmarks used (at the first stiffness)
  align::RigidTransform motion;     // neutral -> scan, from the landmarks (the starting pose)
  double data_rms = 0;              // point-to-plane RMS over the matches of the last iteration
  double match_ms = 0, solve_ms = 0;  // time in closest points, in assembling and solving
};

/// Deforms the precomputed neutral onto `scan` (passed validate_mesh; `scan_query` built from
/// it) through the expression's `landmarks` (lying on the scan). The result has the neutral's
/// topology and vertex order, per-vertex UVs from the scan where it has them, and lies on the
/// scan where the scan sees it. `source` names the scan in messages.
CorrespondResult track(const TrackPrecomputation& pre, const Mesh& scan, const geometry::MeshQuery& scan_query,
                       const landmarks::Landmarks& landmarks, const TrackOptions& options, const std::string& source,
                       TrackReport* report = nullptr);

/// Over holes and shadows: the rows of V (#V by any number of columns: positions, texture
/// coordinates; triangles F #F by 3) that are not `seen` (#V flags) moved to the thin-plate
/// continuation of the seen ones, the minimiser of |Lap V|^2 (uniform Laplacian) with the seen
/// rows held. Returns how many moved (0 when every
/// vertex is seen, or none is).
int fill_unseen(Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const std::vector<bool>& seen);

/// Which vertices of a correspondence (V #V by 3) the scan sees: those on it (within `tolerance`)
/// and not on its rim (a border edge or vertex, where the projection collapses what it did not
/// see). The first 48 (the landmarks) count as seen.
std::vector<bool> seen_by_scan(const Eigen::MatrixXd& V, const geometry::MeshQuery& scan_query, double tolerance);

/// Distance of each landmark to the scan's border (its holes and the edge of what it saw; the
/// query's borders()); infinity for a scan without border. #48.
Eigen::VectorXd landmark_border_distance(const landmarks::Landmarks& landmarks, const geometry::MeshQuery& scan);

}  // namespace facerig::correspond
