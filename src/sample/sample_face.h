// facerig's own sample data: a synthetic face, scanned like a range scanner would,
// in neutral and the six universal expressions, with facerig-48 landmarks and ground truth.
#pragma once
#include <filesystem>
#include <functional>
#include <vector>

namespace facerig::sample {

struct SampleOptions {
  unsigned seed = 1;        // identity, skin tone, head motion and noise all follow the seed
  double noise_mm = 0.15;   // depth noise of the simulated scanner (sigma, mm)
  double landmark_noise_mm = 0.3;  // tangential noise on the written landmarks (sigma, mm)
  double max_rotation_deg = 3;     // head motion between captures: rotation up to this angle
  double max_translation_mm = 5;   // ... and translation up to this length (neutral: none)
  double material_step_mm = 0.5;   // spacing of the surface the scanner sees (finer than a pixel)
  double gt_step_mm = 1.25;        // spacing of the ground-truth meshes in gt/
  double pixel_mm = 0.6;           // scanner pixel pitch at the face (sets the vertex count)
  int texture_supersample = 2;     // texture pixels per scan pixel along each axis
};

/// Writes a subject directory (shared/design/subject-format.md) into `dir`:
/// subject.json, <expr>.ply (+ <expr>.png texture, named in the PLY header) and
/// <expr>.landmarks.json for neutral, joy, sadness, fear, anger, surprise, disgust,
/// and gt/<expr>.gt.obj + gt/<expr>.landmarks.gt.json with the ground truth (plus
/// gt/truth.json: camera, scanner settings, head motions). Each file is written
/// atomically and subject.json last, so a folder that has one is complete. The same
/// seed and options give the same bytes. `progress(done, total)` is called after each
/// expression. Returns the files written. Throws facerig::Error.
std::vector<std::filesystem::path> write_sample_subject(
    const std::filesystem::path& dir, const SampleOptions& options = {},
    const std::function<void(int done, int total)>& progress = {});

}  // namespace facerig::sample
