// One photo with 2D landmarks to a textured 3D face in template topology: fit the model,
// then take the texture from the photo.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/mesh.h"
#include "reconstruct/fit.h"
#include "reconstruct/photo_texture.h"

namespace facerig::reconstruct {

struct ReconstructOptions {
  FitOptions fit;
  int texture_size = 1024;
  bool texture = true;
  bool neutral = false;  // write the face without the expressions fitted (a neutral face, for transfer)
};

struct Reconstruction {
  Mesh face;          // the fitted face (model frame, mm), textured from the photo; its expressions
                      // removed with ReconstructOptions::neutral (the texture is taken with them)
  FitResult fit;
  PhotoTexture texture;
  double texture_ms = 0;
};

/// `source` names the photo in messages.
Reconstruction reconstruct(const FaceModel& model, const Image& photo, const landmarks::Points2D& points,
                           const ReconstructOptions& options, const std::string& source);

/// The report: camera, pose, coefficients and their plausibility, expression weights, the landmark
/// noise assumed and measured, per-landmark reprojection errors (px), texture shares.
nlohmann::ordered_json reconstruction_report(const Reconstruction& r);

}  // namespace facerig::reconstruct
