// Viseme and eyes-closed shapes made on the template itself, for rigs that have none: jaw
// rotation, lip rounding and protrusion, spreading, closure and the lower lip under the
// teeth, sized from the face's own landmarks.
#pragma once
#include <vector>

#include "core/mesh.h"

namespace facerig::speech {

/// "viseme_PP" ... "viseme_U" (the 14 visemes but sil) and "eyes_closed" for a face in
/// template topology (V #V by 3 with the 48 landmark vertices first, F its triangles), in its
/// units and frame (the face's axes come from its landmarks). Throws when V has fewer than
/// 48 vertices.
std::vector<MorphTarget> builtin_visemes(const Mesh& face);

}  // namespace facerig::speech
