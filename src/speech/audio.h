// Recorded sound in and out: any file libsndfile reads (WAV, FLAC, Ogg/Vorbis, AIFF, ...), at
// any rate and channel count, as mono floats; resampling with libsamplerate.
#pragma once
#include <cstdint>
#include <filesystem>
#include <vector>

namespace facerig::speech {

struct Audio {
  std::vector<float> samples;  // mono, in [-1, 1]
  int sample_rate = 16000;
  double duration() const { return sample_rate > 0 ? double(samples.size()) / sample_rate : 0; }
};

/// Reads a sound file, its channels averaged to mono. Throws facerig::Error naming the file
/// for one libsndfile cannot read (with its reason), an empty one, or non-finite samples.
Audio read_audio(const std::filesystem::path& path);

/// Writes by extension (.wav 16-bit PCM, .flac 16-bit, .ogg Vorbis), atomically.
void write_audio(const std::filesystem::path& path, const Audio& audio);

/// `audio` at `rate` Hz (libsamplerate's medium-quality sinc; the same audio when the rate
/// already is `rate`).
Audio resample(const Audio& audio, int rate);

/// 16-bit PCM of `audio` (clipped to [-1, 1]).
std::vector<std::int16_t> to_pcm16(const Audio& audio);

/// The inverse of to_pcm16.
Audio from_pcm16(const std::vector<std::int16_t>& samples, int sample_rate);

}  // namespace facerig::speech
