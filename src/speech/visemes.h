// Phonemes to visemes, and the viseme weights over time: coarticulation (Cohen-Massaro
// dominance functions), blinks and an expression layer.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "speech/tts.h"

namespace facerig::speech {

/// The 15 Oculus visemes in their usual order: sil PP FF TH DD kk CH SS nn RR aa E I O U.
const std::vector<std::string>& viseme_names();

/// The viseme of an espeak-ng mnemonic in a voice (data/speech/visemes.json, compiled in):
/// the mnemonic as is, without trailing marks, by its first letter, else the voice's default.
/// Throws for a voice the table lacks, naming the ones it has.
std::string viseme_of(const std::string& phoneme, const std::string& voice);

/// A stretch of the timeline: [start, end) seconds, its viseme and phoneme.
struct Cue {
  double start = 0, end = 0;
  std::string viseme, phoneme;
};

/// Cues in order, without gaps, from 0 to the audio's duration: a "sil" cue before the
/// first phoneme, each phoneme until the next.
std::vector<Cue> cues_of(const Speech& speech);

struct MotionOptions {
  double fps = 30;
  unsigned seed = 1;                         // blink times
  std::map<std::string, double> expression;  // shapes held while speaking, e.g. joy=0.4
  bool blink = true;
};

/// Sampled weights, one value per frame (frame i at i / fps, through the audio's end).
struct Tracks {
  double fps = 30;
  int frames = 0;
  std::map<std::string, std::vector<double>> weights;  // "viseme_PP", ..., "eyes_closed", "joy"
};

/// Viseme weights by dominance blending: every cue dominates around its centre, rising
/// before and decaying after it (bilabials and labiodentals sharper and stronger, so lips do
/// close at every p, b, m), weights normalised across cues so neighbours blend and pauses
/// pull to rest. Blinks at random intervals (2-6 s, seeded), and the expression held with
/// 0.3 s ramps, eased off while the lips close so they do not press through each other.
Tracks motion_tracks(const Speech& speech, const std::vector<Cue>& cues, const MotionOptions& options = {});

}  // namespace facerig::speech
