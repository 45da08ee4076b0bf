// Transfer: a base rig's shapes onto another face in template topology, given only its
// neutral. Two methods: the seed paper's bounding-box scaling (its equations 4-6) and
// deformation transfer (Sumner & Popovic 2004, "Deformation Transfer for Triangle Meshes"),
// which carries each triangle's deformation, here anchored to the base's displacement so that
// the gradients decide the local shape and not a drift integrated over the face.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "rig/rig.h"

namespace facerig::transfer {

enum class Method {
  bbox,         // the paper: M' = (s_x M_x, s_y M_y, s_z M_z), s the bounding-box ratios after alignment
  deformation,  // per-triangle deformation gradients, anchored, solved in the least-squares sense
  none,         // zero displacements: the "do nothing" baseline for evaluations
  copy,         // the base's displacements as they are (turned into the target's frame): no adaptation
};

/// "bbox", "deformation", "copy", "none"; throws naming the accepted ones.
Method parse_method(const std::string& text);

struct TransferOptions {
  Method method = Method::deformation;
  /// Strength mu of the low-pass filter (geometry/smooth_field.h) applied to the base's shapes
  /// before any method: the base's correspondence noise (each capture's range noise, skin that
  /// slid) is not the expression and should not reach another face. 0: the shapes as they are.
  /// 30: on same-intensity pairs (docs/transfer.md) the transferred shapes' roughness falls
  /// from 2.7x the truth's to 0.5x and the error by 0.03-0.06 mm for every method; mu = 100 and
  /// 300 change the error by < 0.01 mm. 60: with the rigs of 2026-12-21 (skull-aided head
  /// motion) the two roughest ICT shapes were 1.21x and 1.24x the truth's at 30, 1.14x and 1.12x
  /// at 60 (1.14x, 1.06x at 100), the error the same to 0.001 mm; 60 costs 20 ms, 100 80 ms.
  double smoothing = 60;
  /// deformation: weight of each vertex's pull |d_i - s D_i|^2 towards the base's displacement at
  /// the target's size s, against the edge terms (0: gradients alone, the translation set from
  /// the stable region). The gradients integrated alone drift over long thin parts (the lips,
  /// the jaw line): with a perfect base rig they added 0.53 mm on an ICT pair where the anchored
  /// solve adds 0.29 (bbox 0.30); 0.1 to 1 give the same within 0.002 mm on real rigs.
  double anchor = 0.3;
  /// deformation: the size s of the anchor's pull, the base's displacement scaled per axis by
  /// the bounding boxes' ratios (bbox: the paper's scaling, equations 4-6) or uniformly by the
  /// centroid sizes' ratio (uniform). The gradients keep the local adaptation either way; the
  /// anchor decides the low frequencies. Same-intensity pairs (docs/transfer.md, 24 shapes):
  /// uniform was above the paper's bbox on 3 shapes (by 0.04-0.14 mm), bbox on none, at 1.356
  /// against 1.335 mm mean. Both exact on the base and on scaled, turned copies of it.
  enum class AnchorScale { bbox, uniform };
  AnchorScale anchor_scale = AnchorScale::bbox;
};

/// "bbox", "uniform"; throws naming the accepted ones. anchor_scale_name is its inverse.
TransferOptions::AnchorScale parse_anchor_scale(const std::string& text);
std::string anchor_scale_name(TransferOptions::AnchorScale scale);

struct TransferResult {
  std::vector<MorphTarget> shapes;  // one per base shape, in the target's frame and units
  nlohmann::ordered_json report;    // alignment, scales, per-shape roughness, times
};

/// The base's shapes for `target` (#V by 3, the same template topology and vertex count as
/// base.neutral, in its own frame and units), in three phases:
///   1. the base's shapes low-passed (options.smoothing);
///   2. the target aligned to the base neutral by rigid Procrustes over all vertices (their
///      correspondence is known) and the shapes made in the base's frame by the method:
///      deformation: for every triangle the base shape's deformation gradient
///      Q = [e1' e2' n'] [e1 e2 n]^-1 (Sumner's fourth vertex) is applied to the target's own
///      edges, and the displacement d minimising, over all three edges of every triangle,
///      |d_j - d_i - (Q - I)(x_j - x_i)|^2 plus anchor * |d_i - S D_i|^2 per vertex is solved
///      for (one sparse Cholesky factorisation for all shapes), S the bounding boxes' per-axis
///      ratios (options.anchor_scale; or the centroid-size ratio);
///   3. turned back into the target's frame and units, with each shape's roughness (mean
///      |L d| in mm, L the uniform Laplacian: geometry/laplacian.h) in the report for the
///      base's shape, the smoothed one and the transferred one.
/// Exact, for every method but copy, on the base itself and on scaled, rotated copies of it:
/// they receive the (smoothed) base shapes, scaled and rotated.
TransferResult transfer_shapes(const rig::Rig& base, const Mesh& target, const TransferOptions& options);
/// The given method with the default options.
TransferResult transfer_shapes(const rig::Rig& base, const Mesh& target, Method method);

}  // namespace facerig::transfer
