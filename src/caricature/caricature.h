// Caricatures and anti-caricatures: a face pushed away from, or pulled towards, the average.
#pragma once
#include <vector>

#include "align/rigid.h"
#include "core/mesh.h"

namespace facerig::caricature {

struct CaricatureOptions {
  double factor = 1.5;     // F > 1 caricature, 0 < F < 1 anti-caricature, 1 the face itself
  bool with_scale = true;  // align the face to the average with a uniform scale (shape, not size)
  /// Exaggerate in the average's principal components instead (its morph targets "pc*",
  /// each one standard deviation): component i of P - A is scaled by 1 + (F-1) s/s_i, s the
  /// mean deviation, so a component exaggerates by how unusual it is for the set rather than
  /// by how large it is; what the components do not span stays as it is.
  bool pca = false;
  /// Exaggerate the shape, not the detail: the difference P - A is split by
  /// geometry/smooth_field.h (strength `smooth`, 0: off) into its smooth part, scaled by F,
  /// and the rest (wrinkles, pores, correspondence noise), kept as it is. Seen on a sim-dev
  /// ICT scan transferred and caricatured at F = 2 against the sample average: the crease
  /// between the brows softens at 30; the folds under the eyes stay (they are in the smooth
  /// part: that scan's eye sockets against the sample faces').
  double smooth = 0;
};

/// The change of the face per unit of F - 1 (#V by 3, the face's units): caricature() without
/// `pca` is exactly P + (F - 1) E vertex by vertex, so a page that has E caricatures at any
/// factor itself. E = P - A_f with A_f the average carried into the face's frame (the
/// similarity that best maps A onto the face), its smooth part only with `smooth`.
/// Throws for different vertex counts.
Eigen::MatrixXd caricature_direction(const Mesh& face, const Mesh& average, const CaricatureOptions& options);

/// The average A carried into the face's frame: the similarity (rigid, and scaled with
/// `with_scale`) that best maps A onto the face, applied to A. #V by 3 in the face's units.
/// Because that map is affine, caricature() without `pca` or `smooth` is exactly
/// A_f + F (P - A_f) vertex by vertex (caricature_direction is P - A_f). Throws for different
/// vertex counts.
Eigen::MatrixXd average_in_face_frame(const Mesh& face, const Mesh& average, bool with_scale = true);

/// P' = A + F (P - A), computed with P aligned onto the average A (rigid, and scaled with
/// `with_scale`) and mapped back, so P' lies in the face's own frame and size: F = 1 gives P,
/// F = 0 the average where the face is, and |P' - A| = F |P - A| vertex by vertex. V of
/// `face` is #V by 3 in its own units; `average` in mm (as facerig average writes it). Throws
/// for different vertex counts, a non-finite or negative factor, or `pca` without components.
Eigen::MatrixXd caricature(const Mesh& face, const Mesh& average, const CaricatureOptions& options);

}  // namespace facerig::caricature
