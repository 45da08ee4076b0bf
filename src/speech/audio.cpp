#include "speech/audio.h"

#include <samplerate.h>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/files.h"

namespace facerig::speech {

Audio read_audio(const std::filesystem::path& path) {
  SF_INFO info{};
  SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
  if (!f) {
    const std::string why = sf_strerror(nullptr);
    throw file_error(path, std::filesystem::exists(path) ? "is not a sound file facerig can read (" + why + "; WAV, FLAC and Ogg are)"
                                                          : "not found");
  }
  Audio a;
  a.sample_rate = info.samplerate;
  std::vector<float> frames(std::size_t(info.frames) * std::size_t(std::max(1, info.channels)));
  const sf_count_t got = sf_readf_float(f, frames.data(), info.frames);
  sf_close(f);
  if (got <= 0 || info.channels <= 0 || info.samplerate <= 0) throw file_error(path, "holds no sound");
  a.samples.resize(std::size_t(got));
  for (sf_count_t i = 0; i < got; ++i) {
    float s = 0;
    for (int c = 0; c < info.channels; ++c) s += frames[std::size_t(i) * std::size_t(info.channels) + std::size_t(c)];
    s /= float(info.channels);
    if (!std::isfinite(s)) throw file_error(path, "holds non-finite samples at " + std::to_string(double(i) / info.samplerate) + " s");
    a.samples[std::size_t(i)] = s;
  }
  return a;
}

void write_audio(const std::filesystem::path& path, const Audio& a) {
  const std::string ext = extension_of(path);
  SF_INFO info{};
  info.samplerate = a.sample_rate;
  info.channels = 1;
  info.format = ext == ".flac" ? SF_FORMAT_FLAC | SF_FORMAT_PCM_16
                : ext == ".ogg" ? SF_FORMAT_OGG | SF_FORMAT_VORBIS
                : ext == ".wav" ? SF_FORMAT_WAV | SF_FORMAT_PCM_16
                                : 0;
  if (!info.format) throw file_error(path, "is not a sound file name facerig writes (.wav .flac .ogg)");
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    SNDFILE* f = sf_open(tmp.c_str(), SFM_WRITE, &info);
    if (!f) throw file_error(path, std::string("cannot be written (") + sf_strerror(nullptr) + ")");
    const sf_count_t put = sf_writef_float(f, a.samples.data(), sf_count_t(a.samples.size()));
    sf_close(f);
    if (put != sf_count_t(a.samples.size())) throw file_error(path, "could not be written whole");
  });
}

Audio resample(const Audio& a, int rate) {
  if (rate <= 0) throw Error("resample: the rate must be positive");
  if (a.sample_rate == rate || a.samples.empty()) {
    Audio same = a;
    same.sample_rate = rate;
    return same;
  }
  const double ratio = double(rate) / a.sample_rate;
  Audio out;
  out.sample_rate = rate;
  out.samples.resize(std::size_t(double(a.samples.size()) * ratio) + 16);
  SRC_DATA d{};
  d.data_in = a.samples.data();
  d.input_frames = long(a.samples.size());
  d.data_out = out.samples.data();
  d.output_frames = long(out.samples.size());
  d.src_ratio = ratio;
  if (const int err = src_simple(&d, SRC_SINC_MEDIUM_QUALITY, 1); err != 0)
    throw Error(std::string("resample: ") + src_strerror(err));
  out.samples.resize(std::size_t(d.output_frames_gen));
  return out;
}

std::vector<std::int16_t> to_pcm16(const Audio& a) {
  std::vector<std::int16_t> out(a.samples.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = std::int16_t(std::lround(std::clamp(a.samples[i], -1.0f, 1.0f) * 32767.0f));
  return out;
}

Audio from_pcm16(const std::vector<std::int16_t>& s, int rate) {
  Audio a;
  a.sample_rate = rate;
  a.samples.resize(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) a.samples[i] = float(s[i]) / 32768.0f;
  return a;
}

}  // namespace facerig::speech
