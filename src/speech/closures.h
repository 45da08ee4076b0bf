// Where the lips close, read off the sound itself. A bilabial stop after a vowel (p, b) cuts
// the sound above the voice bar within a few milliseconds: the lips shut the mouth's radiation,
// and what is left (a voiced closure's buzz) lies below 500 Hz, which pre-emphasis damps. The
// steepest fall of the pre-emphasised energy is that moment. espeak-ng reports a stop at its
// release instead, so typed speech closed the lips 20-40 ms late, and a recording aligned to
// espeak-ng's rendering carried that to the recording's release: against festival's voices,
// whose segmentation starts a stop at its closure, p landed 60-90 ms late (bench/lipsync_bench
// --festival: 143 of 288 p/b/m onsets within 40 ms before, 199 after; median of all boundaries
// 33.6 -> 22.5 ms).
#pragma once
#include <optional>
#include <vector>

#include "speech/tts.h"

namespace facerig::speech {

struct ClosureOptions {
  double window_s = 0.010;  // energy window
  double hop_s = 0.0025;    // one energy frame per 2.5 ms
  double span_s = 0.010;    // the fall: energy span_s/2 after minus span_s/2 before
  double min_fall_db = 8;   // a smaller fall is no closure (a closure after silence, a weak voice)
  double after_pause_s = 0.06;  // a stop after a pause: its closure, silent like the pause, taken to last this long
};

/// Per frame (frame f centred at f hop + window / 2), the log energy in dB of `samples`
/// (mono, `sample_rate` Hz) after pre-emphasis (0.97).
std::vector<float> closure_energy(const std::vector<float>& samples, int sample_rate, const ClosureOptions& options = {});

struct Fall {
  double time = 0;  // seconds: where the energy falls fastest
  double db = 0;    // by how much over span_s
};

/// The steepest fall of `energy` (closure_energy) within [from, to] seconds; nothing when the
/// window is off the sound or the fall is under options.min_fall_db.
std::optional<Fall> steepest_fall(const std::vector<float>& energy, double from, double to, const ClosureOptions& options = {});

/// Moves each p and b of espeak-ng's `speech` to where its closure starts in its own audio.
/// espeak-ng reports a stop where its burst begins, after the closure's 20-40 ms of silence
/// (measured on its en-us voices: the pre-emphasised energy is at digital silence from 20-40 ms
/// before the event to the event); the lips close at the start of that silence, and phonetic
/// segmentations (festival's, and so its alignment truth) start the stop there. The steepest
/// fall in the 80 ms before the event is taken. A stop after a pause (or at the start) has no
/// fall, its closure being as silent as the pause: it is put options.after_pause_s before its
/// release, not before the pause's start (against festival's voices, whose segmentation gives an
/// utterance-initial p 80-90 ms of closure, "Please" began 70-90 ms late; p/b/m within 40 ms
/// 215 -> 220 of 288, median 22.1 -> 21.3 ms). Other stops with no fall (after a fricative, a
/// weak voice) stay: moving them too made the median 27.5 ms.
void move_stops_to_closures(Speech& speech, const ClosureOptions& options = {});

}  // namespace facerig::speech
