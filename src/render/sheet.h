// The seed paper's figure sheets, drawn from a rig: expressions at 0/25/50/75/100 %
// (its Figure 4), displacement magnitude as a colour map (Figure 3 bottom) and displacement
// vectors from the neutral (Figure 3 middle).
#pragma once
#include <string>
#include <vector>

#include "core/image.h"
#include "render/renderer.h"
#include "rig/rig.h"

namespace facerig::render {

enum class SheetKind { expressions, heatmap, vectors, shapes };

/// "expressions", "heatmap", "vectors", "shapes"; throws naming the accepted ones.
SheetKind parse_sheet(const std::string& text);

struct SheetOptions {
  int cell_width = 220, cell_height = 260;   // one rendered face
  View view = View::front;
  std::vector<std::string> shapes;           // empty: every shape of the rig, in its order
  std::vector<double> steps{0, 0.25, 0.5, 0.75, 1};  // expressions: the columns
  double vector_scale = 1;                   // vectors: drawn this many times their length
  std::string title;                         // empty: a title from the kind and the rig
};

/// expressions: a row per shape, a column per step, labelled. shapes: a cell per shape at
/// full weight (a viseme set at a glance). heatmap: a cell per shape,
/// the neutral coloured by |M^k| on one scale for all (0 to the largest 99th percentile),
/// with a labelled scale bar in the rig's units. vectors: a cell per shape, the neutral in
/// grey with the segment P_0 -> P_0 + s M^k drawn at the vertices of the template's second
/// subdivision level (ids below 2456, evenly spread). Throws for a rig without shapes or a
/// shape it lacks.
Image figure_sheet(const rig::Rig& rig, SheetKind kind, const SheetOptions& options = {});

/// The paper's Figure 8: `face` pushed from or pulled towards `average` at each factor (a
/// column each, labelled anti-caricature / original / caricature), and with `pca` a second
/// row exaggerated in the average's principal components. `with_scale` as in
/// caricature::CaricatureOptions. Uses the cell size and view of `options`.
Image caricature_sheet(const Mesh& face, const Mesh& average, const std::vector<double>& factors, bool with_scale,
                       bool pca, const SheetOptions& options = {});

}  // namespace facerig::render
