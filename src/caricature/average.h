// The average face of several faces in template topology, with a mean texture and the
// principal components of how the faces differ from it.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace facerig::caricature {

struct AverageOptions {
  bool with_scale = false;   // generalised Procrustes with uniform scale (shape only, not size)
  int texture_size = 1024;   // side of the mean texture
  int max_modes = 50;        // principal components kept (at most #faces - 1)
};

struct FaceAverage {
  /// V the mean (#V by 3, mm, in the first face's frame), F the template's triangles, a
  /// frontal per-vertex UV layout with the mean texture (where inputs have textures), and
  /// one morph target "pc1", "pc2", ... per principal component: a unit direction times its
  /// standard deviation (so weight 1 is one standard deviation).
  Mesh mesh;
  /// Standard deviation of each component as the RMS displacement per vertex, mm (the
  /// component's morph target moves the vertices by that much, on average in the RMS sense).
  std::vector<double> deviations;
  nlohmann::ordered_json report;   // per face: scale, rotation, RMS to the mean, texture used
};

/// Generalised Procrustes alignment of `faces` (template topology: same vertex count and
/// triangles; units converted to mm), the mean of each vertex, the texture of each face baked
/// into one layout and averaged where the faces cover it, and PCA of the aligned faces.
/// `names` label the faces in the report and errors. Throws for mismatched topologies.
FaceAverage average_faces(const std::vector<Mesh>& faces, const std::vector<std::string>& names,
                          const AverageOptions& options = {});

}  // namespace facerig::caricature
