// facerig speak: typed text spoken by a rig.
#include "app/verbs.h"

#include <algorithm>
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
#include "speech/builtin_visemes.h"
#include "speech/tts.h"
#include "speech/visemes.h"
#include "transfer/transfer.h"

namespace facerig::app {
namespace fs = std::filesystem;

int run_speak(const SpeakArgs& a) {
  std::string text = a.text;
  if (!a.text_file.empty()) {
    if (!text.empty()) throw Error("speak: give the text or --text-file, not both");
    text = read_file(a.text_file);
  }
  rig::Rig r = rig::read_rig(a.rig);
  if (!a.visemes.empty()) {
    // The viseme rig's shapes (another face, template topology) carried onto this face.
    const rig::Rig v = rig::read_rig(a.visemes);
    rig::Rig only;
    only.neutral = v.neutral;
    for (const auto& s : v.shapes)
      if (s.name.rfind("viseme_", 0) == 0 || s.name == "eyes_closed") only.shapes.push_back(s);
    if (only.shapes.empty()) throw file_error(a.visemes, "has no viseme_* or eyes_closed shapes");
    transfer::TransferResult t =
        naming_file(a.rig, [&] { return transfer::transfer_shapes(only, r.neutral, transfer::Method::deformation); });
    for (auto& s : t.shapes) {
      if (MorphTarget* own = r.find(s.name))
        own->D = std::move(s.D);  // the given viseme set wins
      else
        r.shapes.push_back(std::move(s));
    }
  }
  // Out of the box: a rig without visemes gets the built-in ones, made on its own template.
  int builtin = 0;
  const bool complete = std::all_of(speech::viseme_names().begin(), speech::viseme_names().end(), [&](const auto& v) {
    return v == "sil" || r.find("viseme_" + v);
  }) && r.find("eyes_closed");
  if (!complete)
    for (auto& s : speech::builtin_visemes(r.neutral))
      if (!r.find(s.name)) {
        r.shapes.push_back(std::move(s));
        ++builtin;
      }
  const speech::Speech sp = speech::synthesise(text, a.lang);
  const auto cues = speech::cues_of(sp);
  speech::MotionOptions mo;
  mo.fps = a.fps;
  mo.seed = a.seed;
  for (const auto& [name, w] : rig::parse_weights(a.expression.empty() ? "" : a.expression)) {
    if (!r.find(name)) throw file_error(a.rig, "has no shape \"" + name + "\" for --expression");
    mo.expression[name] = w;
  }
  const speech::Tracks tracks = speech::motion_tracks(sp, cues, mo);
  std::vector<std::string> missing;
  for (const auto& v : speech::viseme_names())
    if (v != "sil" && !r.find("viseme_" + v)) missing.push_back("viseme_" + v);
  if (!missing.empty()) throw Error("speak: viseme shapes missing: " + missing[0]);  // built-ins fill every gap
  if (builtin > 0 && !a.quiet)
    std::printf("%s: %d shapes built in on the template (jaw, lips, eyelids): the rig had none of them\n",
                a.rig.filename().string().c_str(), builtin);

  const fs::path wav = a.out.string() + ".wav", json = a.out.string() + ".visemes.json", glb = a.out.string() + ".glb";
  speech::write_wav(wav, sp);
  nlohmann::ordered_json j;
  j["audio"] = wav.filename().string();
  j["duration"] = sp.duration();
  j["language"] = a.lang;
  j["text"] = text;
  j["cues"] = nlohmann::ordered_json::array();
  for (const auto& c : cues)
    j["cues"].push_back({{"start", c.start}, {"end", c.end}, {"viseme", c.viseme}, {"phoneme", c.phoneme}});
  j["fps"] = tracks.fps;
  for (const auto& [name, w] : tracks.weights) j["tracks"][name] = w;
  write_file_atomically(json, j.dump() + "\n");
  io::MorphAnimation anim;
  anim.name = "speech: " + text.substr(0, 60);
  anim.weights = Eigen::MatrixXd::Zero(tracks.frames, Eigen::Index(r.shapes.size()));
  for (int f = 0; f < tracks.frames; ++f) anim.times.push_back(f / tracks.fps);
  for (std::size_t k = 0; k < r.shapes.size(); ++k)
    if (auto it = tracks.weights.find(r.shapes[k].name); it != tracks.weights.end())
      for (int f = 0; f < tracks.frames; ++f) anim.weights(f, Eigen::Index(k)) = it->second[std::size_t(f)];
  rig::write_animated_rig(glb, r, anim, {{"text", text}, {"language", a.lang}, {"fps", tracks.fps}, {"audio", wav.filename().string()}});
  std::vector<fs::path> written{wav, json, glb};
  if (a.video) {
    const fs::path mp4 = a.out.string() + ".mp4";
    render::VideoOptions vo;
    vo.fps = a.fps;
    vo.audio = wav;
    Progress progress("video", 1, a.quiet);
    render::write_video(mp4, r, anim, vo, progress.callback());
    progress.done();
    written.push_back(mp4);
  }
  print_written(written);
  return 0;
}


}  // namespace facerig::app
