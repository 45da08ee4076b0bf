// facerig pose and animate: a face from shape weights, an animation from keys.
#include "app/verbs.h"

#include "app/output.h"
#include "core/error.h"
#include "io/mesh_io.h"
#include "rig/animate.h"
#include "rig/arkit.h"
#include "rig/rig.h"

namespace facerig::app {
namespace fs = std::filesystem;

int run_pose(const PoseArgs& a) {
  const rig::Weights w = naming_option("--weights", [&] { return rig::parse_weights(a.weights); });
  rig::Rig r = rig::read_rig(a.rig);
  Mesh face = r.neutral;
  face.V = naming_file(a.rig, [&] { return rig::pose(r, w); });
  print_written(io::write_mesh(a.out, face));
  return 0;
}

int run_animate(const AnimateArgs& a) {
  if (a.curve != "linear" && a.curve != "smooth") throw Error("--curve must be linear or smooth");
  if (a.keys.empty() == a.arkit_csv.empty()) throw Error("animate: give --keys or --arkit-csv");
  const auto keys = a.arkit_csv.empty() ? naming_option("--keys", [&] { return rig::parse_keys(a.keys); })
                                        : rig::read_arkit_csv(a.arkit_csv, a.timecode_fps);
  const rig::Rig r = rig::read_rig(a.rig);
  if (!(a.fps > 0 && a.fps <= 1000)) throw file_error(a.rig, "--fps must be in (0, 1000]");
  io::MorphAnimation anim = naming_file(
      a.rig, [&] { return rig::animate(r, keys, a.fps, a.curve == "smooth" ? rig::Curve::smooth : rig::Curve::linear); });
  anim.name = a.arkit_csv.empty() ? "keys: " + a.keys : "ARKit take: " + a.arkit_csv.filename().string();
  nlohmann::json info = {{"fps", a.fps}, {"curve", a.curve}};
  if (a.arkit_csv.empty()) info["keys"] = a.keys;
  else info["arkit_csv"] = {{"file", a.arkit_csv.string()}, {"rows", keys.size()}, {"timecode_fps", a.timecode_fps}};
  rig::write_animated_rig(a.out, r, anim, info);
  print_written({a.out});
  return 0;
}


}  // namespace facerig::app
