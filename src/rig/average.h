// The average expression base (the seed paper's future work): several people's rigs in
// template topology averaged into one, each normalised to a common size first.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rig/rig.h"

namespace facerig::rig {

struct AverageResult {
  Rig rig;
  nlohmann::ordered_json report;  // per person: scale applied; per shape: who has it, how each differs
};

/// Generalised Procrustes alignment of the rigs' neutrals (rotation, translation, uniform
/// scale, to their mean centroid size), then each person's shapes rotated and scaled into that
/// common frame and averaged per shape name over the people that have the shape. The result's
/// neutral is the mean neutral, in mm, with the first rig's texture and UVs (the same vertex is
/// the same point of the face in every rig, so its colour still fits). `names` label the
/// people in the report. Throws when the rigs differ in vertex count or share no shape.
AverageResult average_rigs(const std::vector<Rig>& rigs, const std::vector<std::string>& names);

}  // namespace facerig::rig
