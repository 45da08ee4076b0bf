// A subject directory: one person's captures (shared/design/subject-format.md).
#pragma once
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "landmarks/facerig48.h"

namespace facerig::geometry {
class MeshQuery;
}

namespace facerig::io {

/// One entry of subject.json's "expressions".
struct CaptureEntry {
  std::string name;                     // "neutral", "joy", "viseme_aa", ...
  std::filesystem::path mesh;           // resolved against the subject folder
  std::optional<std::filesystem::path> landmarks;  // a facerig-48 file, or
  nlohmann::json landmark_vertices;     // {"contour_r1": 1225, ...} (null when absent)
  std::string gltf_mesh;                // glTF: which mesh
  std::string morph_target;             // glTF: which morph target, applied at weight 1
};

/// Finds the 48 landmarks on a capture that has no landmark file (automatic detection):
/// the capture's name ("neutral", ...), its mesh file, the mesh and its surface; `source`
/// names the capture in errors. Called from parallel tasks (one per capture): must be thread-safe.
using LandmarkDetector = std::function<landmarks::Landmarks(const std::string& capture, const std::filesystem::path& mesh_file,
                                                            const Mesh& mesh, const geometry::MeshQuery& surface,
                                                            const std::string& source)>;

struct Subject {
  std::filesystem::path dir;
  std::string name;
  std::string units;                    // mm, cm, dm or m
  std::vector<CaptureEntry> captures;   // neutral first, then in file order
  /// Set by the caller: used for entries with neither "landmarks" nor "landmark_vertices"
  /// (allowed only when read_subject was told so).
  LandmarkDetector detect_landmarks;

  const CaptureEntry* find(const std::string& name) const;
};

/// Reads DIR/subject.json (or the file itself when given) and checks every named file
/// exists. Errors name the file and the entry. With `landmarks_optional`, an entry may
/// name no landmarks (they are to be detected: set Subject::detect_landmarks).
Subject read_subject(const std::filesystem::path& dir_or_file, bool landmarks_optional = false);

/// Parses subject.json text; `dir` resolves relative paths, files are not checked.
Subject parse_subject(std::string_view json_text, const std::filesystem::path& dir,
                      const std::string& source, bool landmarks_optional = false);

/// A capture loaded: its mesh and its 48 landmarks, checked to lie on the mesh.
struct Capture {
  std::string name;
  Mesh mesh;
  landmarks::Landmarks landmarks;
  // The mesh's ray-cast / closest-point structure, built for the landmark check; callers
  // that query the mesh again (correspondence) reuse it instead of building another.
  std::shared_ptr<const geometry::MeshQuery> surface;
};

/// Reads the mesh and landmarks of one entry. Errors name the file and the entry.
/// Textures are read for the neutral only (a rig uses the neutral's, as in the seed
/// paper) unless `all_textures`.
Capture load_capture(const Subject& subject, const CaptureEntry& entry, bool all_textures = false);

}  // namespace facerig::io
