#include "speech/speak.h"

#include <algorithm>

#include "core/error.h"
#include "speech/builtin_visemes.h"
#include "transfer/transfer.h"

namespace facerig::speech {

rig::Rig viseme_shapes(const rig::Rig& source) {
  rig::Rig only;
  only.neutral = source.neutral;
  for (const auto& s : source.shapes)
    if (s.name.rfind("viseme_", 0) == 0 || s.name == "eyes_closed") only.shapes.push_back(s);
  if (only.shapes.empty()) throw Error("has no viseme_* or eyes_closed shapes");
  return only;
}

int give_visemes(rig::Rig& r, const rig::Rig* visemes) {
  if (visemes) {
    transfer::TransferResult t = transfer::transfer_shapes(*visemes, r.neutral, transfer::Method::deformation);
    for (auto& s : t.shapes) {
      if (MorphTarget* own = r.find(s.name))
        own->D = std::move(s.D);  // the given viseme set wins
      else
        r.shapes.push_back(std::move(s));
    }
  }
  // Out of the box: a rig without visemes gets the built-in ones, made on its own template.
  int builtin = 0;
  const bool complete = std::all_of(viseme_names().begin(), viseme_names().end(), [&](const auto& v) {
    return v == "sil" || r.find("viseme_" + v);
  }) && r.find("eyes_closed");
  if (!complete)
    for (auto& s : builtin_visemes(r.neutral))
      if (!r.find(s.name)) {
        r.shapes.push_back(std::move(s));
        ++builtin;
      }
  return builtin;
}

Spoken speak(const rig::Rig& r, const std::string& text, const SpeakOptions& o) {
  return speak(r, synthesise(text, o.language), text, o);
}

Spoken speak(const rig::Rig& r, Speech speech, const std::string& text, const SpeakOptions& o) {
  for (const auto& [name, w] : o.expression)
    if (!r.find(name)) throw Error("the rig has no shape \"" + name + "\" for the expression");
  Spoken out;
  out.speech = std::move(speech);
  out.cues = cues_of(out.speech);
  MotionOptions mo;
  mo.fps = o.fps;
  mo.seed = o.seed;
  mo.expression = o.expression;
  out.tracks = motion_tracks(out.speech, out.cues, mo);
  for (const auto& v : viseme_names())
    if (v != "sil" && !r.find("viseme_" + v)) throw Error("speak: viseme shapes missing: viseme_" + v);  // give_visemes fills every gap
  const Tracks& tracks = out.tracks;
  io::MorphAnimation& anim = out.animation;
  anim.name = "speech: " + text.substr(0, 60);
  anim.weights = Eigen::MatrixXd::Zero(tracks.frames, Eigen::Index(r.shapes.size()));
  for (int f = 0; f < tracks.frames; ++f) anim.times.push_back(f / tracks.fps);
  for (std::size_t k = 0; k < r.shapes.size(); ++k)
    if (auto it = tracks.weights.find(r.shapes[k].name); it != tracks.weights.end())
      for (int f = 0; f < tracks.frames; ++f) anim.weights(f, Eigen::Index(k)) = it->second[std::size_t(f)];
  return out;
}

nlohmann::ordered_json timeline_json(const Spoken& s, const std::string& text, const std::string& language,
                                     const std::string& audio_name) {
  nlohmann::ordered_json j;
  j["audio"] = audio_name;
  j["duration"] = s.speech.duration();
  j["language"] = language;
  j["text"] = text;
  j["cues"] = nlohmann::ordered_json::array();
  for (const auto& c : s.cues)
    j["cues"].push_back({{"start", c.start}, {"end", c.end}, {"viseme", c.viseme}, {"phoneme", c.phoneme}});
  j["fps"] = s.tracks.fps;
  for (const auto& [name, w] : s.tracks.weights) j["tracks"][name] = w;
  return j;
}

}  // namespace facerig::speech
