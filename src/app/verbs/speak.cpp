// facerig speak: typed text spoken by a rig.
#include "app/verbs.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/output.h"
#include "app/progress.h"
#include "core/error.h"
#include "core/files.h"
#include "io/gltf.h"
#include "render/video.h"
#include "rig/animate.h"
#include "rig/rig.h"
#include "speech/audio.h"
#include "speech/recording.h"
#include "speech/speak.h"

namespace facerig::app {
namespace fs = std::filesystem;

Spoken speak_to_files(const SpeakArgs& a) {
  std::string text = a.text;
  if (!a.text_file.empty()) {
    if (!text.empty()) throw Error("speak: give the text or --text-file, not both");
    text = read_file(a.text_file);
  }
  if (!a.audio.empty() && text.empty())
    throw Error("speak --audio: give the recording's transcript with --text or --text-file (recognising speech without a transcript is not done yet)");
  rig::Rig r = rig::read_rig(a.rig);
  int builtin = 0;
  if (!a.visemes.empty()) {
    // The viseme rig's shapes (another face, template topology) carried onto this face.
    const rig::Rig v = rig::read_rig(a.visemes);
    const rig::Rig only = naming_file(a.visemes, [&] { return speech::viseme_shapes(v); });
    builtin = naming_file(a.rig, [&] { return speech::give_visemes(r, &only); });
  } else {
    builtin = speech::give_visemes(r);
  }
  speech::SpeakOptions o;
  o.language = a.lang;
  o.fps = a.fps;
  o.seed = a.seed;
  for (const auto& [name, w] : naming_option("--expression", [&] { return rig::parse_weights(a.expression); })) {
    if (!r.find(name)) throw file_error(a.rig, "has no shape \"" + name + "\" for --expression");
    o.expression[name] = w;
  }
  nlohmann::ordered_json alignment;
  speech::Spoken s;
  if (!a.audio.empty()) {
    // The user's recording: the transcript's phonemes timed to it (speech/recording.h).
    const speech::Audio recording = speech::read_audio(a.audio);
    speech::AlignedRecording aligned = speech::align_recording(recording, text, a.lang, a.audio.string());
    alignment = {{"recording", a.audio.filename().string()}, {"speech_seconds", aligned.speech_seconds},
                 {"synthetic_seconds", aligned.synthetic_seconds}, {"path_cost", aligned.path_cost}, {"ms", aligned.ms}};
    s = speech::speak(r, std::move(aligned.speech), text, o);
  } else {
    s = speech::speak(r, text, o);
  }
  if (builtin > 0 && !a.quiet)
    std::printf("%s: %d shapes built in on the template (jaw, lips, eyelids): the rig had none of them\n",
                a.rig.filename().string().c_str(), builtin);

  Spoken out;
  out.duration = s.speech.duration();
  const fs::path wav = a.out.string() + ".wav", json = a.out.string() + ".visemes.json", glb = a.out.string() + ".glb";
  speech::write_wav(wav, s.speech);
  nlohmann::ordered_json timeline = speech::timeline_json(s, text, a.lang, wav.filename().string());
  if (!alignment.is_null()) timeline["alignment"] = alignment;
  write_file_atomically(json, timeline.dump() + "\n");
  rig::write_animated_rig(glb, r, s.animation,
                          {{"text", text}, {"language", a.lang}, {"fps", s.tracks.fps}, {"audio", wav.filename().string()}});
  out.written = {wav, json, glb};
  if (a.video) {
    const fs::path mp4 = a.out.string() + ".mp4";
    render::VideoOptions vo;
    vo.fps = a.fps;
    vo.audio = wav;
    Progress progress("video", 1, a.quiet);
    render::write_video(mp4, r, s.animation, vo, progress.callback());
    progress.done();
    out.written.push_back(mp4);
  }
  return out;
}

int run_speak(const SpeakArgs& a) {
  print_written(speak_to_files(a).written);
  return 0;
}

}  // namespace facerig::app
