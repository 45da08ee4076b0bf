// facerig pose and animate: a face from shape weights, an animation from keys.
#include "app/verbs.h"

#include "app/output.h"
#include "core/error.h"
#include "io/mesh_io.h"
#include "rig/animate.h"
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
  const auto keys = naming_option("--keys", [&] { return rig::parse_keys(a.keys); });
  const rig::Rig r = rig::read_rig(a.rig);
  if (!(a.fps > 0 && a.fps <= 1000)) throw file_error(a.rig, "--fps must be in (0, 1000]");
  io::MorphAnimation anim = naming_file(
      a.rig, [&] { return rig::animate(r, keys, a.fps, a.curve == "smooth" ? rig::Curve::smooth : rig::Curve::linear); });
  anim.name = "keys: " + a.keys;
  rig::write_animated_rig(a.out, r, anim, {{"keys", a.keys}, {"fps", a.fps}, {"curve", a.curve}});
  print_written({a.out});
  return 0;
}


}  // namespace facerig::app
