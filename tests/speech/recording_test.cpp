// A recorded voice: reading sound files of any rate and channel count, the warp that times a
// transcript's phonemes to the recording, clear refusals, and `facerig speak --audio`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "core/error.h"
#include "core/stats.h"
#include "core/files.h"
#include "io/gltf.h"
#include "rig/rig.h"
#include "speech/audio.h"
#include "speech/mfcc.h"
#include "speech/recording.h"
#include "speech/tts.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace facerig;
using facerig::test::error_of;

namespace {

// A 16-bit PCM WAV with `channels` interleaved channels, written byte by byte (so the test
// does not lean on the reader's own library to make its input).
void write_wav_by_hand(const fs::path& path, const std::vector<std::int16_t>& interleaved, int rate, int channels) {
  std::string b;
  auto u32 = [&](std::uint32_t v) { b.append(reinterpret_cast<const char*>(&v), 4); };
  auto u16 = [&](std::uint16_t v) { b.append(reinterpret_cast<const char*>(&v), 2); };
  const auto data = std::uint32_t(interleaved.size() * 2);
  b += "RIFF";
  u32(36 + data);
  b += "WAVEfmt ";
  u32(16);
  u16(1);
  u16(std::uint16_t(channels));
  u32(std::uint32_t(rate));
  u32(std::uint32_t(rate * channels * 2));
  u16(std::uint16_t(channels * 2));
  u16(16);
  b += "data";
  u32(data);
  b.append(reinterpret_cast<const char*>(interleaved.data()), data);
  write_file_atomically(path, b);
}

speech::Audio sine(double hz, double seconds, int rate) {
  speech::Audio a;
  a.sample_rate = rate;
  for (int i = 0; i < int(seconds * rate); ++i) a.samples.push_back(float(0.5 * std::sin(2 * std::numbers::pi * hz * i / rate)));
  return a;
}

int zero_crossings(const speech::Audio& a) {
  int n = 0;
  for (std::size_t i = 1; i < a.samples.size(); ++i) n += (a.samples[i - 1] < 0) != (a.samples[i] < 0);
  return n;
}


}  // namespace

TEST(Recording, SoundFilesOfAnyRateAndChannelsReadAsMono) {
  const fs::path dir = test::scratch("recording-files");
  // Stereo at 8 kHz: left a sine, right silent -> the mono mix is half the sine.
  std::vector<std::int16_t> stereo;
  for (int i = 0; i < 8000; ++i) {
    stereo.push_back(std::int16_t(16000 * std::sin(2 * std::numbers::pi * 200 * i / 8000.0)));
    stereo.push_back(0);
  }
  write_wav_by_hand(dir / "stereo.wav", stereo, 8000, 2);
  const speech::Audio a = speech::read_audio(dir / "stereo.wav");
  EXPECT_EQ(a.sample_rate, 8000);
  ASSERT_EQ(a.samples.size(), 8000u);
  EXPECT_NEAR(*std::max_element(a.samples.begin(), a.samples.end()), 16000.0 / 32768 / 2, 1e-3);
  // FLAC and Ogg round trips, and resampling keeps the pitch.
  const speech::Audio tone = sine(440, 1.0, 22050);
  for (const char* name : {"tone.flac", "tone.ogg", "tone.wav"}) {
    speech::write_audio(dir / name, tone);
    const speech::Audio back = speech::read_audio(dir / name);
    EXPECT_EQ(back.sample_rate, 22050) << name;
    EXPECT_NEAR(double(back.samples.size()), 22050.0, 50.0) << name;
    EXPECT_NEAR(zero_crossings(back), 880, 6) << name;
  }
  const speech::Audio r16 = speech::resample(tone, 16000);
  EXPECT_NEAR(double(r16.samples.size()), 16000.0, 16.0);
  EXPECT_NEAR(zero_crossings(r16), 880, 4);
  // Refusals name the file.
  write_file_atomically(dir / "notes.wav", "these are words, not sound");
  const std::string bad = error_of([&] { speech::read_audio(dir / "notes.wav"); });
  EXPECT_NE(bad.find("notes.wav"), std::string::npos) << bad;
  EXPECT_NE(bad.find("not a sound file"), std::string::npos) << bad;
  EXPECT_NE(error_of([&] { speech::read_audio(dir / "missing.wav"); }).find("not found"), std::string::npos);
  EXPECT_NE(error_of([&] { speech::write_audio(dir / "x.mp3", tone); }).find(".wav .flac .ogg"), std::string::npos);
}

TEST(Recording, AnotherVoiceSlowerAndNoisyIsTimedWithinTheGoal) {
  // "Recordings": espeak-ng's female variant, 20 % slower and lower, with noise at 20 dB SNR;
  // their own phoneme events are the truth. Aligned with the default voice. The goal (issue:
  // median <= 20 ms, 95th percentile <= 60 ms) over four sentences' boundaries together.
  std::vector<double> err, raw;
  std::mt19937 rng(5);
  for (const std::string text : {"The birch canoe slid on the smooth planks.", "Please bring me the map before we leave the boat.",
                                 "Glue the sheet to the dark blue background.", "My mother baked a big apple pie for the party."}) {
    speech::SynthesisOptions voice;
    voice.variant = "f3";
    voice.rate = 140;
    voice.pitch = 35;
    const speech::Speech truth = speech::synthesise(text, "en-us", voice);
    speech::Audio rec = speech::from_pcm16(truth.samples, truth.sample_rate);
    double power = 0;
    for (float v : rec.samples) power += double(v) * v / double(rec.samples.size());
    std::normal_distribution<float> noise(0, float(std::sqrt(power / 100)));
    for (float& v : rec.samples) v += noise(rng);
    const speech::AlignedRecording a = speech::align_recording(rec, text, "en-us", "voice.wav");
    ASSERT_EQ(a.speech.phonemes.size(), truth.phonemes.size()) << text;
    for (std::size_t i = 1; i < truth.phonemes.size(); ++i) {
      EXPECT_EQ(a.speech.phonemes[i].phoneme, truth.phonemes[i].phoneme);
      EXPECT_GE(a.speech.phonemes[i].time, a.speech.phonemes[i - 1].time);
      err.push_back(1000 * std::abs(a.speech.phonemes[i].time - truth.phonemes[i].time));
      raw.push_back(1000 * std::abs(a.synthetic.phonemes[i].time - truth.phonemes[i].time));
    }
    // The sound handed on is the recording itself.
    EXPECT_EQ(a.speech.samples.size(), rec.samples.size());
    EXPECT_EQ(a.speech.sample_rate, rec.sample_rate);
  }
  const double median = percentile(err, 0.5), p95 = percentile(err, 0.95);
  std::printf("f3 at 140 wpm with noise: %zu boundaries, median %.1f ms, p95 %.1f ms (unwarped: median %.0f ms)\n", err.size(), median, p95,
              percentile(raw, 0.5));
  EXPECT_LE(median, 20.0);
  EXPECT_LE(p95, 60.0);
  // Without the warp the default voice's times are far off (the recordings are 20 % slower).
  EXPECT_GT(percentile(raw, 0.5), 3 * median);
}

TEST(Recording, APauseTheSpeakerMakesBetweenWordsDelaysTheNextWord) {
  // espeak-ng's female variant says the line, and a 400 ms pause is put before "map" (as
  // festival's voices pause there); the default voice runs on without one. The phonemes after
  // the pause wait for it: the m of "map" lands within the 40 ms a lip closure counts as hit
  // (30 ms; 8 ms with pauses of 0.2 to 0.5 s alike before the features' forward masking, whose
  // onset after a silence is sharper than after a vowel). Without pauses in the warp
  // (min_pause_s 0) it pairs the silence with the quiet frames nearby: 382 ms off (before the
  // masking: 27-59 ms for pauses of 0.2-0.3 s, 430 ms for 0.4).
  const std::string text = "Please bring me the map before we leave the boat.";
  speech::SynthesisOptions voice;
  voice.variant = "f3";
  const speech::Speech truth = speech::synthesise(text, "en-us", voice);
  ASSERT_GE(truth.word_starts.size(), 5u);
  const double at = truth.word_starts[4], pause = 0.4;  // "map"
  speech::Audio rec = speech::from_pcm16(truth.samples, truth.sample_rate);
  rec.samples.insert(rec.samples.begin() + std::ptrdiff_t(at * rec.sample_rate), std::size_t(pause * rec.sample_rate), 0.0f);
  double power = 0;
  for (float v : rec.samples) power += double(v) * v / double(rec.samples.size());
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0, float(std::sqrt(power / 1000)));  // 30 dB
  for (float& v : rec.samples) v += noise(rng);
  auto map_error_ms = [&](double min_pause_s) {
    speech::RecordingOptions o;
    o.min_pause_s = min_pause_s;
    const speech::AlignedRecording a = speech::align_recording(rec, text, "en-us", "paused.wav", o);
    EXPECT_EQ(a.speech.phonemes.size(), truth.phonemes.size());
    for (std::size_t i = 0; i < truth.phonemes.size() && i < a.speech.phonemes.size(); ++i)
      if (truth.phonemes[i].phoneme == "m" && truth.phonemes[i].time >= at - 1e-3)
        return 1000 * std::abs(a.speech.phonemes[i].time - (truth.phonemes[i].time + pause));
    ADD_FAILURE() << "no m after the pause";
    return 1e9;
  };
  const double with = map_error_ms(0.15), without = map_error_ms(0);
  std::printf("the m after a 400 ms pause: %.1f ms off with pauses, %.1f ms without\n", with, without);
  EXPECT_LE(with, 40) << "without pauses: " << without << " ms";
  EXPECT_GT(without, 2 * with + 20);
}

TEST(Recording, FeaturesKeepASoundsOnsetAndMaskItsSteadyPart) {
  // A 300 ms noise burst. With forward masking its onset keeps its energy and the steady part
  // 100 ms on lies well below it (what the past predicts fades); without, both are the same.
  const int rate = 16000;
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0, 0.1f);
  std::vector<float> burst(std::size_t(rate), 0.0f);
  for (int i = rate / 10; i < rate / 10 + int(0.3 * rate); ++i) burst[std::size_t(i)] = g(rng);
  auto onset_over_steady_db = [&](double masking) {
    speech::FeatureOptions o;
    o.deltas = o.normalise = false;
    o.forward_masking = masking;
    const Eigen::MatrixXf X = speech::mfcc(burst, rate, o);
    const int onset = int(std::ceil(0.1 / o.hop_s));  // the first frame wholly inside the burst
    return X(onset, 0) - X.col(0).segment(onset + 10, 5).mean();
  };
  const double masked = onset_over_steady_db(1), plain = onset_over_steady_db(0);
  EXPECT_GT(masked, 6) << "without masking: " << plain << " dB";
  EXPECT_NEAR(plain, 0, 1.5);
}

TEST(Recording, SilenceAWrongTranscriptAndTooShortAreRefused) {
  speech::Audio quiet;
  quiet.sample_rate = 16000;
  quiet.samples.assign(32000, 0.0f);
  EXPECT_NE(error_of([&] { speech::align_recording(quiet, "hello", "en-us", "quiet.wav"); }).find("quiet.wav: the recording is silent"),
            std::string::npos);
  const speech::Speech hi = speech::synthesise("Hi.", "en-us");
  const speech::Audio short_hi = speech::from_pcm16(hi.samples, hi.sample_rate);
  const std::string longer = error_of([&] {
    speech::align_recording(short_hi, "This transcript is far longer than the recording could ever hold, with many words in it.", "en-us", "hi.wav");
  });
  EXPECT_NE(longer.find("is it this recording's transcript"), std::string::npos) << longer;
  speech::Audio blip;
  blip.sample_rate = 16000;
  blip.samples.assign(800, 0.3f);
  EXPECT_NE(error_of([&] { speech::align_recording(blip, "hi", "en-us", "blip.wav"); }).find("too short"), std::string::npos);
}

TEST(RecordingCli, SpeakTimesTheVisemesToAFlacRecording) {
  const fs::path dir = test::scratch("recording-cli");
  rig::write_rig(dir / "rig.glb", test::sample_rig());
  speech::SynthesisOptions voice;
  voice.variant = "m3";
  voice.rate = 210;
  const std::string text = "Olá, eu sou um rosto que fala.";
  const speech::Speech v = speech::synthesise(text, "pt-br", voice);
  const speech::Audio rec = speech::resample(speech::from_pcm16(v.samples, v.sample_rate), 44100);
  speech::write_audio(dir / "voice.flac", rec);
  auto r = test::run_cli("speak '" + (dir / "rig.glb").string() + "' --audio '" + (dir / "voice.flac").string() + "' --text '" + text +
                         "' --lang pt-br -o '" + (dir / "line").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(read_file(dir / "line.visemes.json"));
  EXPECT_NEAR(j["duration"].get<double>(), rec.duration(), 1e-3);  // OUT.wav is the recording
  EXPECT_EQ(j["alignment"]["recording"], "voice.flac");
  EXPECT_GT(j["alignment"]["speech_seconds"].get<double>(), 0.5);
  const speech::Audio out = speech::read_audio(dir / "line.wav");
  EXPECT_EQ(out.sample_rate, 44100);
  EXPECT_NEAR(out.duration(), rec.duration(), 1e-3);
  const auto anim = io::read_gltf_animation(dir / "line.glb");
  ASSERT_TRUE(anim.has_value());
  EXPECT_NEAR(anim->times.back(), rec.duration(), 0.05);
  // Without a transcript, and with an unreadable file: clear errors, nothing written.
  r = test::run_cli("speak '" + (dir / "rig.glb").string() + "' --audio '" + (dir / "voice.flac").string() + "' -o '" + (dir / "none").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("transcript"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "none.wav"));
  write_file_atomically(dir / "text.wav", "not sound");
  r = test::run_cli("speak '" + (dir / "rig.glb").string() + "' --audio '" + (dir / "text.wav").string() + "' --text hi -o '" + (dir / "bad").string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("text.wav"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad.wav"));
}
