// Animation of a rig's shape weights from keys (conventions.md: --keys "0:neutral; 1:joy=1").
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "io/gltf.h"
#include "rig/rig.h"

namespace facerig::rig {

struct Key {
  double time = 0;  // seconds
  Weights weights;  // shapes not named are 0; "neutral" means all 0
};

/// Parses "TIME:weights; TIME:weights; ..." with increasing times; throws naming the bad key.
std::vector<Key> parse_keys(const std::string& text);

enum class Curve { linear, smooth };

/// Weights sampled at `fps` from the first key to the last (the last key's time included):
/// linear between keys, as in the seed paper, or smooth (eased in and out: smoothstep).
/// Columns follow rig.shapes. Throws for shapes the rig lacks.
io::MorphAnimation animate(const Rig& rig, const std::vector<Key>& keys, double fps, Curve curve);

/// The rig as GLB with the animation of its morph weights; `info` (keys, fps, curve, ...)
/// goes into the facerig extras beside the rig's metadata.
void write_animated_rig(const std::filesystem::path& path, const Rig& rig, const io::MorphAnimation& animation,
                        const nlohmann::json& info = {});

}  // namespace facerig::rig
