// Videos of a rig's animation: every frame rendered offscreen and piped to ffmpeg
// (H.264, with the sound as AAC when given).
#pragma once
#include <filesystem>
#include <functional>

#include "io/gltf.h"
#include "render/renderer.h"
#include "rig/rig.h"

namespace facerig::render {

struct VideoOptions {
  int width = 640, height = 480;  // rounded up to even sizes (H.264's 4:2:0 needs them)
  double fps = 30;
  View view = View::front;
  std::filesystem::path audio;    // a WAV file, or empty
};

struct VideoResult {
  int frames = 0;
  double seconds = 0;       // frames / fps
  double render_ms = 0;     // drawing and read-back, all frames
  double total_ms = 0;      // with encoding
};

/// Duration of a PCM WAV file in seconds; throws naming the file when it is not one.
double wav_seconds(const std::filesystem::path& path);

/// Renders `animation` (weights per rig shape, sampled at its own times) at `fps` from its
/// first time: frame i shows the weights at t0 + i / fps, interpolated linearly. The video
/// lasts as long as the animation or the sound, whichever is longer (the last pose holds).
/// Written to a temporary name, then renamed; ffmpeg's complaint is in the error when it fails.
/// `progress(done, total)` after each frame.
VideoResult write_video(const std::filesystem::path& out, const rig::Rig& rig, const io::MorphAnimation& animation,
                        const VideoOptions& options = {}, const std::function<void(int, int)>& progress = {});

}  // namespace facerig::render
