// The rig: a neutral face in template topology plus named displacement shapes
// M^k = P_k - P_0 (the seed paper's displacement matrices), and posing with weights.
#pragma once
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/mesh.h"
#include "io/gltf.h"

namespace facerig::rig {

struct Rig {
  Mesh neutral;                     // V #V by 3, template topology, texture, per-vertex UV
  std::vector<MorphTarget> shapes;  // name + D #V by 3, in the neutral's frame and units
  nlohmann::json metadata = nlohmann::json::object();  // convention, sources, alignment per shape

  const MorphTarget* find(const std::string& name) const;
  MorphTarget* find(const std::string& name);
};

/// Shape weights: ("joy", 0.6), ...
using Weights = std::vector<std::pair<std::string, double>>;

/// Parses "joy=0.6,surprise=0.3" (conventions.md); throws naming the bad item.
Weights parse_weights(const std::string& text);

/// P_0 + sum_k w_k M^k (#V by 3). Throws for a shape the rig lacks (listing those it has)
/// or a non-finite weight.
Eigen::MatrixXd pose(const Rig& rig, const Weights& weights);

/// Writes the rig as GLB: the neutral as base, one morph target per shape named in
/// extras.targetNames, metres with the source units in asset.extras.facerig, the metadata
/// under asset.extras.facerig.rig.
void write_rig(const std::filesystem::path& path, const Rig& rig);

/// Reads a rig GLB (any GLB with morph targets reads as one).
Rig read_rig(const std::filesystem::path& path);

/// A rig GLB with what else it holds, the file read and parsed once (info, render): its
/// asset.extras.facerig ({} when absent) and the first morph-weight animation.
struct RigFile {
  Rig rig;
  nlohmann::json facerig_extras = nlohmann::json::object();
  std::optional<io::MorphAnimation> animation;
};
RigFile read_rig_file(const std::filesystem::path& path);

}  // namespace facerig::rig
