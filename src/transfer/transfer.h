// Transfer: a base rig's shapes onto another face in template topology, given only its
// neutral. Two methods: the seed paper's bounding-box scaling (its equations 4-6) and
// deformation transfer (Sumner & Popovic 2004), which carries each triangle's deformation.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "rig/rig.h"

namespace facerig::transfer {

enum class Method {
  bbox,         // the paper: M' = (s_x M_x, s_y M_y, s_z M_z), s the bounding-box ratios after alignment
  deformation,  // per-triangle deformation gradients, solved for positions in the least-squares sense
  none,         // zero displacements: the "do nothing" baseline for evaluations
};

/// "bbox", "deformation", "none"; throws naming the accepted ones.
Method parse_method(const std::string& text);

struct TransferResult {
  std::vector<MorphTarget> shapes;  // one per base shape, in the target's frame and units
  nlohmann::ordered_json report;    // alignment, scales, per-shape sizes, times
};

/// The base's shapes for `target` (#V by 3, the same template topology and vertex count as
/// base.neutral, in its own frame and units). The target is aligned to the base neutral by
/// rigid Procrustes over all vertices (their correspondence is known); the shapes are made
/// in the base's frame and turned back. deformation: for every triangle the base shape's
/// deformation gradient Q = [e1' e2' n'] [e1 e2 n]^-1 (Sumner's fourth vertex) is applied to
/// the target's own edges, and the displacement field whose edges match best (all three
/// edges of every triangle, one sparse Cholesky factorisation for all shapes) is solved for;
/// its free translation is fixed so that the stable region (nose bridge, eye corners,
/// temples, forehead) moves as the base's does, scaled by the faces' size ratio. Exact for
/// the base itself and for scaled, rotated copies of it.
TransferResult transfer_shapes(const rig::Rig& base, const Mesh& target, Method method);

}  // namespace facerig::transfer
