// ARKit's 52 blendshapes: the names phones, game engines and face-capture apps drive a face
// with (Apple, ARFaceAnchor.BlendShapeLocation), a source's shapes mapped onto them, and the
// takes Live Link Face records as CSV.
//
// Names and order: Apple's documentation groups them eyes (left, right), mouth and jaw, brows,
// cheeks, nose, tongue; Live Link Face writes its CSV columns in the same order with the first
// letter capitalised (EyeBlinkLeft). "Left" is the subject's own left, as in ICT-FaceKit's _L
// (checked by the tests: eyeBlinkLeft moves the eye on the face frame's +x side).
#pragma once
#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/mesh.h"
#include "rig/animate.h"

namespace facerig::rig {

inline constexpr int kArkitCount = 52;

/// The 52 names in Apple's order: eyeBlinkLeft ... tongueOut.
const std::array<std::string_view, kArkitCount>& arkit_names();

/// Index of an ARKit name (case of the first letter ignored: EyeBlinkLeft too), -1 when none.
int arkit_index(std::string_view name);

struct ArkitShapes {
  std::vector<MorphTarget> shapes;  // 52, in arkit_names() order (a missing one is all zero)
  std::vector<std::string> from;    // #52: the source shapes each was made of ("browInnerUp_L+browInnerUp_R"), "" if missing
  std::vector<std::string> missing; // ARKit names no source shape gave
};

/// The 52 ARKit shapes from a source's shapes (#V by 3 each, one topology): a shape named as
/// ARKit names it (or with a capital first letter) is taken as it is; ICT-FaceKit's names map
/// X_L -> XLeft and X_R -> XRight; ARKit's two unsided shapes that ICT splits (browInnerUp,
/// cheekPuff) are the sum of both halves. Other source shapes (ICT's PupilDilate, cheekRaiser,
/// a model's modes) are not used. `vertices` #V gives the size of a missing shape's zeros.
ArkitShapes arkit_shapes(const std::vector<MorphTarget>& source, Eigen::Index vertices);

/// Reads a Live Link Face take (CSV): a header "Timecode,BlendShapeCount,<shape>,..." then one
/// row per frame. Timecode is HH:MM:SS:FF or HH:MM:SS:FF.fff (FF the frame at `timecode_fps`,
/// with its fraction); times count from the first row. Shape columns are ARKit names (either
/// case of the first letter); other columns (HeadYaw, LeftEyePitch, ...) are skipped. Each row
/// becomes a key of the 52 weights found. Throws naming the file, row and column of anything
/// unreadable, and for a take without ARKit columns or rows.
std::vector<Key> read_arkit_csv(const std::filesystem::path& path, double timecode_fps = 60);
/// The same from the file's text; `source` names it in messages.
std::vector<Key> parse_arkit_csv(std::string_view text, const std::string& source, double timecode_fps = 60);

}  // namespace facerig::rig
