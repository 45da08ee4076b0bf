// Face models in template topology: a mean face and principal modes (each one standard
// deviation, so coefficients are N(0, 1)), optionally expression blendshapes; a GLB with the
// mean as base and one morph target per mode (the reconstruction issue's model format).
#pragma once
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "reconstruct/ibug_layout.h"
#include "rig/rig.h"

namespace facerig::reconstruct {

struct FaceModel {
  Mesh mean;                             // template topology (9648 vertices), mm
  std::vector<MorphTarget> modes;        // "mode_1", ...: one standard deviation each
  std::vector<MorphTarget> expressions;  // blendshapes at weight 1 ("joy", ...), may be empty
  std::string source;                    // where the model came from
  IbugLayout ibug68;                     // the source's own iBUG points, where it had them
  /// Imports only: how the mean's shading departs from the source mean's, in degrees between
  /// the mean's vertex normals and the source's smooth (interpolated) normals at the same
  /// points of the skin (mean and 95th percentile over the vertices on the source): flat, the
  /// template as corresponded onto the source's triangles; smooth, as written (spacing evened
  /// out, moved along its normals to the source's shading); and how far that moved it (mm).
  struct Resampling {
    double flat_mean_deg = 0, flat_p95_deg = 0, smooth_mean_deg = 0, smooth_p95_deg = 0;
    double moved_mean_mm = 0, moved_max_mm = 0;
  };
  std::optional<Resampling> resampling;
  /// RMS displacement per vertex of each mode (mm): how much the model varies along it.
  std::vector<double> mode_rms() const;
};

/// A model from faces in template topology (rigs, or meshes from correspond): generalised
/// Procrustes, the mean, and up to `max_modes` principal components (#faces - 1 at most).
FaceModel model_from_faces(const std::vector<Mesh>& faces, const std::vector<std::string>& names,
                           int max_modes = 50, bool with_scale = false);

/// The model's expressions from rigs of people (template topology): per shape name, the mean
/// of the rigs' displacements, each turned and scaled into the model's frame by the similarity
/// that takes its neutral onto the model's mean. Replaces `model.expressions`; throws when a
/// rig is not in template topology.
void set_expressions_from_rigs(FaceModel& model, const std::vector<rig::Rig>& rigs);

/// ICT-FaceKit's identity model, resampled into the template: its generic neutral is put
/// into correspondence through its facerig-48 landmark vertices (DIR/facerig48.json), and each
/// identity mode (DIR/identities/identity*.obj, file minus neutral, weights N(0, 1)) is carried
/// by vertex ids onto the template's points, so its modes become ours. The mean's points are
/// spread evenly over the source (geometry/relax_on_surface.h) and moved along their normals
/// until the mean shades as the source's smooth-shaded mean (geometry/fit_normals.h): laid on
/// the source's flat triangles, the finer template showed their facets as ripples. Up to `max_modes`.
/// With `expressions` (ICT's expressions/ folder: one OBJ per ARKit blendshape) each file
/// minus the neutral becomes an expression, named by its file. `progress(done, total)` per
/// mode. Throws naming the file that is missing or does not fit.
FaceModel import_ict_model(const std::filesystem::path& dir, int max_modes = 100,
                           const std::function<void(int, int)>& progress = {},
                           const std::filesystem::path& expressions = {});

/// The Surrey Face Model (eos's sfm_shape_3448.bin; its facerig-48 vertex ids from
/// facerig48.json beside it), resampled into the template: the mean corresponded through the
/// landmark vertices, each component (times the square root of its eigenvalue, one standard
/// deviation) carried by vertex ids; the mean evened out and shaded as for ICT (SFM's 3448
/// vertices are fewer than the template's 9648: its facets showed most). With `blendshapes` (expression_blendshapes_3448.bin) the
/// six expressions too, named as facerig names them (happiness -> joy).
FaceModel import_sfm_model(const std::filesystem::path& shape, const std::filesystem::path& blendshapes = {},
                           int max_modes = 100);

/// Reads a model GLB written by write_model (or any GLB whose morph targets are the modes:
/// targets named in extras.facerig.model.expressions are expressions, the rest modes).
/// Throws naming the file when it has no modes.
FaceModel read_model(const std::filesystem::path& path);

/// Writes the GLB (metres, units in extras) with the model's description in extras.facerig.model.
void write_model(const std::filesystem::path& path, const FaceModel& model);

}  // namespace facerig::reconstruct
