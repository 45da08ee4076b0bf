// A rig speaking typed text: its viseme shapes (carried over from a viseme rig, or built in
// on the template), espeak-ng's audio and phonemes, the weight tracks and their animation.
// The CLI (facerig speak), the studio and the demo all speak through these functions.
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/gltf.h"
#include "rig/rig.h"
#include "speech/tts.h"
#include "speech/visemes.h"

namespace facerig::speech {

/// The shapes of `source` a face speaks with: viseme_* and eyes_closed, on source's neutral.
/// Throws facerig::Error ("has no viseme_* or eyes_closed shapes"; the caller names the file)
/// when there are none.
rig::Rig viseme_shapes(const rig::Rig& source);

/// Gives `rig` every shape speech drives: `visemes` (viseme_shapes of another face in
/// template topology, or nullptr) carried over by deformation transfer, the given set winning
/// over the rig's own; then, if the rig still lacks a viseme or eyes_closed, the built-in
/// shapes (jaw, lips, eyelids) on its template for every shape it lacks. Returns how many were
/// built in. Throws what transfer throws (the rig not in template topology).
int give_visemes(rig::Rig& rig, const rig::Rig* visemes = nullptr);

struct SpeakOptions {
  std::string language = "en-us";            // espeak-ng voice: en-us, pt-br, pt
  double fps = 30;                           // frames per second of the tracks
  unsigned seed = 1;                         // blink times
  std::map<std::string, double> expression;  // shapes held while speaking, e.g. joy=0.4
};

struct Spoken {
  Speech speech;                 // audio and phoneme events
  std::vector<Cue> cues;         // the viseme timeline, 0 to the audio's duration
  Tracks tracks;                 // sampled weights by shape name
  io::MorphAnimation animation;  // tracks as #frames by #rig.shapes weights, in the rig's shape order
};

/// Speaks `text` with `rig` (which give_visemes has completed): synthesis, cues, motion
/// tracks, and the animation of the rig's shapes (shapes without a track stay at 0). Throws
/// when the rig lacks a viseme shape or a shape of the expression.
Spoken speak(const rig::Rig& rig, const std::string& text, const SpeakOptions& options = {});

/// The same with the sound and its phoneme times given (a recording aligned by
/// speech/recording.h); `title` names the animation. options.language is not used.
Spoken speak(const rig::Rig& rig, Speech speech, const std::string& title, const SpeakOptions& options = {});

/// The viseme timeline (OUT.visemes.json, conventions.md): audio file name, duration,
/// language, text, cues, fps and tracks.
nlohmann::ordered_json timeline_json(const Spoken& spoken, const std::string& text, const std::string& language,
                                     const std::string& audio_name);

}  // namespace facerig::speech
