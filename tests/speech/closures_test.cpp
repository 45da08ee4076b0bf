// Stops moved from espeak-ng's release to their closure: on literal sounds, and on espeak-ng's own.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "speech/audio.h"
#include "speech/closures.h"
#include "speech/tts.h"

using namespace facerig;

namespace {

// A 16 kHz sound: a 1 kHz tone, silent over [silent_from, silent_to) seconds.
speech::Speech tone_with_gap(double length, double silent_from, double silent_to) {
  speech::Speech s;
  s.sample_rate = 16000;
  s.samples.resize(std::size_t(length * s.sample_rate));
  for (std::size_t i = 0; i < s.samples.size(); ++i) {
    const double t = double(i) / s.sample_rate;
    if (t < silent_from || t >= silent_to) s.samples[i] = std::int16_t(8000 * std::sin(2 * std::numbers::pi * 1000 * t));
  }
  return s;
}

}  // namespace

TEST(Closures, AStopReportedAtItsReleaseMovesToWhereTheSoundStops) {
  // "a p a": the sound stops at 0.300 s, the burst comes at 0.340 s, where espeak-ng would put p.
  speech::Speech s = tone_with_gap(0.6, 0.300, 0.340);
  s.phonemes = {{"a", 0.0}, {"p", 0.340}, {"a", 0.345}};
  speech::move_stops_to_closures(s);
  EXPECT_NEAR(s.phonemes[1].time, 0.300, 0.005);
  EXPECT_DOUBLE_EQ(s.phonemes[0].time, 0.0);
  EXPECT_DOUBLE_EQ(s.phonemes[2].time, 0.345);
}

TEST(Closures, AStopAfterAPauseClosesBeforeItsReleaseAndNotAStopStays) {
  // Silence from the start to 0.2 s, a b released there after a pause: its closure is silent,
  // taken to last 60 ms. An m at a fall is not a stop and stays; a fall more than 80 ms before
  // a stop is another sound's, and a stop after a vowel with no fall stays.
  speech::Speech s = tone_with_gap(0.6, 0.0, 0.200);
  s.phonemes = {{"_:", 0.0}, {"b", 0.200}};
  speech::move_stops_to_closures(s);
  EXPECT_NEAR(s.phonemes[1].time, 0.140, 1e-9);
  speech::Speech m = tone_with_gap(0.6, 0.300, 0.450);
  m.phonemes = {{"a", 0.0}, {"m", 0.350}, {"p", 0.450}};
  speech::move_stops_to_closures(m);
  EXPECT_DOUBLE_EQ(m.phonemes[1].time, 0.350);
  EXPECT_DOUBLE_EQ(m.phonemes[2].time, 0.450);
}

TEST(Closures, EspeakStopsStartWhereTheirSoundFalls) {
  // espeak-ng's own rendering: after synthesise, each p and b that follows a vowel sits at a
  // fall of at least 8 dB (its energy over the next 10 ms below the last 10 ms).
  const speech::Speech s = speech::synthesise("a happy baby kept a puppy", "en-us");
  const speech::ClosureOptions o;
  const std::vector<float> e = speech::closure_energy(speech::from_pcm16(s.samples, s.sample_rate).samples, s.sample_rate, o);
  int stops = 0, at_fall = 0;
  for (const auto& p : s.phonemes) {
    if (p.phoneme != "p" && p.phoneme != "b") continue;
    ++stops;
    if (const auto f = speech::steepest_fall(e, p.time - 0.006, p.time + 0.006, o)) at_fall += f->db >= o.min_fall_db;
  }
  EXPECT_GE(stops, 6);
  EXPECT_GE(at_fall, stops - 1) << "of " << stops << " stops";
}
