// A recorded voice and its transcript -> the phonemes timed to the recording, in any
// espeak-ng language, with no acoustic model: espeak-ng says the transcript, dynamic time
// warping over MFCCs (speech/mfcc.h, speech/dtw.h) aligns its audio to the recording, and
// espeak-ng's phoneme times are carried through the warp. Pauses the speaker makes longer (or
// shorter) than espeak-ng become stretches of the warp, so the visemes wait with the voice.
// The approach of aligning synthetic speech to natural speech by DTW follows Malfrère and
// Dutoit (1997), "High-quality speech synthesis for phonetic speech segmentation".
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "speech/audio.h"
#include "speech/tts.h"

namespace facerig::speech {

struct RecordingOptions {
  int feature_rate = 16000;     // both sounds are compared at this rate
  double max_seconds = 120;     // longer recordings: split them (the warp's memory grows with length squared)
  double length_ratio = 2.5;    // refuse a transcript whose speech is this much longer or shorter than the recording's
  double silence_dbfs = -50;    // a recording whose loudest 10 ms is below this is silent
  double min_pause_s = 0.15;    // a silence this long between two words of the recording is a pause the
                                // warp may hold on the word before (0: none); shorter ones are closures
  int warp_max_run = 3;         // the warp's slope limit (DtwOptions::max_run): neither sound passes over
                                // more than this many frames of the other at once (0: no limit)
};

struct AlignedRecording {
  Speech speech;                 // the recording (16-bit mono at its own rate) with the phonemes timed to it
  Speech synthetic;              // espeak-ng's rendering of the transcript, with its own times
  double speech_seconds = 0;     // of the recording, above its noise floor
  double synthetic_seconds = 0;  // the same of the synthetic rendering
  double path_cost = 0;          // mean feature distance along the warp (lower: a closer match)
  double ms = 0;                 // time taken
};

/// Times the phonemes of `text` (language an espeak-ng voice: en-us, pt-br, ...) to
/// `recording`. `source` names the recording in errors. Throws facerig::Error for a silent or
/// too short recording, one over options.max_seconds, an empty transcript, or a transcript whose
/// speech is far longer or shorter than the recording's (saying how long each is).
AlignedRecording align_recording(const Audio& recording, const std::string& text, const std::string& language,
                                 const std::string& source, const RecordingOptions& options = {},
                                 const SynthesisOptions& voice = {});

/// The warp itself, for tests and tools: the time in `b` of each time in `a` (seconds), given
/// both sounds at the same rate. Monotonic; 0 maps to 0 and the end to the end.
struct Warp {
  std::vector<double> boundary;  // boundary[i]: the position in b (in frames) of a's frame boundary i, i = 0..#a frames
  double hop_s = 0.010, offset_s = 0.0075;
  double operator()(double t_a) const;
};
Warp warp_between(const Audio& a, const Audio& b, double* path_cost = nullptr);

}  // namespace facerig::speech
