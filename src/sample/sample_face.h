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
};

/// Writes a subject directory (shared/design/subject-format.md) into `dir`:
/// subject.json, <expr>.ply (+ <expr>.png texture, named in the PLY header) and
/// <expr>.landmarks.json for neutral, joy, sadness, fear, anger, surprise, disgust,
/// and gt/<expr>.gt.obj + gt/<expr>.landmarks.gt.json with the ground truth.
/// `progress(done, total)` is called after each expression. Returns the files written.
std::vector<std::filesystem::path> write_sample_subject(
    const std::filesystem::path& dir, const SampleOptions& options = {},
    const std::function<void(int done, int total)>& progress = {});

}  // namespace facerig::sample
